#!/usr/bin/env bash
# The table commands of CI, in one place: the workflow .github/workflows/tables.yml (a matrix
# of bearing definitions x shards, then a merge per bearing) and .ci/run both call this
# script, so what they build and compare cannot drift apart.
#
#   scripts/tables.sh list                      definitions, as a JSON array (the matrix)
#   scripts/tables.sh name DEF                  the bearing's name (its table is NAME.tbl)
#   scripts/tables.sh build DEF OUTDIR          the whole table -> OUTDIR/NAME.tbl
#   scripts/tables.sh build-shard DEF K N OUTDIR  slice K of N -> OUTDIR/NAME.shard-K-of-N
#   scripts/tables.sh merge DEF OUT SHARD...    shards (any order) -> table OUT
#   scripts/tables.sh compare DEF BUILT         BUILT must equal the committed table beside
#                                               DEF, byte for byte (missing: a failure too)
#
# table-gen runs as `cargo run --release -q -p table-gen --` unless TABLE_GEN names another
# command.
set -euo pipefail
cd "$(dirname "$0")/.."

read -r -a table_gen <<<"${TABLE_GEN:-cargo run --release -q -p table-gen --}"

usage() {
  sed -n '6,13s/^# \{0,1\}//p' "$0" >&2
  exit 2
}

name_of() {
  local n
  n=$(sed -n 's/^name *= *"\(.*\)".*/\1/p' "$1" | head -n 1)
  [ -n "$n" ] || { echo "FAIL: $1 has no 'name = \"...\"' line" >&2; exit 1; }
  printf '%s\n' "$n"
}

cmd=${1:-}
[ -n "$cmd" ] || usage
shift
case "$cmd" in
  list)
    [ $# -eq 0 ] || usage
    first=1
    printf '['
    for d in tables/*.toml; do
      [ $first -eq 1 ] || printf ','
      printf '"%s"' "$d"
      first=0
    done
    printf ']\n'
    ;;
  name)
    [ $# -eq 1 ] || usage
    name_of "$1"
    ;;
  build)
    [ $# -eq 2 ] || usage
    "${table_gen[@]}" build "$1" --out-dir "$2" --quiet
    ;;
  build-shard)
    [ $# -eq 4 ] || usage
    "${table_gen[@]}" build "$1" --shard "$2/$3" --out-dir "$4" --quiet
    ;;
  merge)
    [ $# -ge 3 ] || usage
    def=$1 out=$2
    shift 2
    mkdir -p "$(dirname "$out")"
    "${table_gen[@]}" merge --bearing "$def" --out "$out" "$@"
    ;;
  compare)
    [ $# -eq 2 ] || usage
    def=$1 built=$2
    committed="$(dirname "$def")/$(name_of "$def").tbl"
    if [ ! -f "$committed" ]; then
      echo "FAIL: $committed is missing for $def: commit the table built here ($built)" >&2
      exit 1
    fi
    if ! cmp -s "$committed" "$built"; then
      echo "FAIL: $committed differs from a fresh build of $def: run 'cargo run --release -p table-gen -- build $def' and commit it" >&2
      exit 1
    fi
    echo "ok: $committed == fresh build of $def"
    ;;
  *) usage ;;
esac
