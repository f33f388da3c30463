#!/usr/bin/env bash
# Tests scripts/fetch-recordings.py without the internet, through its --base (a local mirror
# laid out as <base>/<repo>/<commit>/<source path>: the same urlopen, hashing and checking
# code as the web, only the address differs). Exit 1 on the first check that fails.
#
#   bash scripts/fetch-recordings-test.sh
#
# 1. A synthetic list (two generated files, their sha256 in a sources.csv and manifest.csv):
#    the fetch fills an empty folder with the same bytes and the list's manifest.csv and
#    README.md; a second run keeps the files without reading the mirror (it is gone); a
#    cached file with other bytes is fetched again; a file whose bytes differ from the list
#    is refused (non-zero exit, the message names it, nothing left under its name); a file
#    missing from the mirror fails, named. Needs nothing but python3.
# 2. The project's list (recordings/): its manifest.csv and sources.csv equal those of the
#    recordings folder ($SPALLGAUGE_RECORDINGS, else ../shared/recordings); a mirror built
#    from that folder (symbolic links at each row's <repo>/<commit>/<source path>) is fetched
#    into an empty folder, every file equal to the folder's; a corrupted copy of one file is
#    refused, named. Without the folder this part fails under CI=true and is left out, with a
#    message, otherwise (the tests' rule, README).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
fetch=(python3 "$root/scripts/fetch-recordings.py")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }
sha() { sha256sum "$1" | cut -d' ' -f1; }

# expect_refusal <file> <log> <command...>: the command exits non-zero and its log names
# <file> with "refused".
expect_refusal() {
  local name=$1 log=$2; shift 2
  if "$@" >"$log" 2>&1; then
    cat "$log" >&2
    fail "the fetch accepted a corrupted $name"
  fi
  grep -q "FAIL: $name: refused, its sha256 is" "$log" || {
    cat "$log" >&2
    fail "the fetch failed, but its message does not name $name as refused"
  }
}

echo "== 1. a synthetic list through a local mirror"
repo=someone/rig-data
commit=0123456789abcdef0123456789abcdef01234567
list=$tmp/list
mirror=$tmp/mirror
mkdir -p "$list" "$mirror/$repo/$commit/raw data"
head -c 70000 /dev/urandom >"$mirror/$repo/$commit/raw data/a b.mat"
head -c 1234 /dev/urandom >"$mirror/$repo/$commit/c.mat"
{
  echo "path,source_repo,source_commit,source_path,sha256"
  echo "set1/a b.mat,$repo,$commit,raw data/a b.mat,$(sha "$mirror/$repo/$commit/raw data/a b.mat")"
  echo "c.mat,$repo,$commit,c.mat,$(sha "$mirror/$repo/$commit/c.mat")"
} >"$list/sources.csv"
{
  echo "path,dataset,sha256"
  echo "set1/a b.mat,X,$(sha "$mirror/$repo/$commit/raw data/a b.mat")"
  echo "c.mat,X,$(sha "$mirror/$repo/$commit/c.mat")"
} >"$list/manifest.csv"
echo "synthetic" >"$list/README.md"

out=$tmp/out
"${fetch[@]}" "$out" --sources "$list/sources.csv" --base "$mirror" >"$tmp/log" 2>&1 ||
  { cat "$tmp/log" >&2; fail "the fetch from a good mirror failed"; }
cmp "$out/set1/a b.mat" "$mirror/$repo/$commit/raw data/a b.mat" || fail "set1/a b.mat differs"
cmp "$out/c.mat" "$mirror/$repo/$commit/c.mat" || fail "c.mat differs"
cmp "$out/manifest.csv" "$list/manifest.csv" || fail "manifest.csv not copied"
cmp "$out/README.md" "$list/README.md" || fail "README.md not copied"
[ "$(grep -c '^fetched ' "$tmp/log")" -eq 2 ] || { cat "$tmp/log" >&2; fail "not 2 files fetched"; }
ok "a good mirror fills an empty folder (2 files, manifest.csv, README.md)"

# The same mirror served over HTTP on the loopback (python3's http.server): the web's code
# path, URL quoting of the spaces in the paths included, with only the prefix changed.
python3 -u -m http.server --bind 127.0.0.1 --directory "$mirror" 0 >"$tmp/http.log" 2>&1 &
http_pid=$!
trap 'kill "$http_pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT
port=""
for _ in $(seq 50); do
  port=$(sed -n 's/^Serving HTTP on .* port \([0-9]*\).*/\1/p' "$tmp/http.log")
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { cat "$tmp/http.log" >&2; fail "the loopback HTTP server did not start"; }
"${fetch[@]}" "$tmp/out-http" --sources "$list/sources.csv" --base "http://127.0.0.1:$port/" >"$tmp/log" 2>&1 ||
  { cat "$tmp/log" >&2; fail "the fetch over HTTP failed"; }
cmp "$tmp/out-http/set1/a b.mat" "$out/set1/a b.mat" && cmp "$tmp/out-http/c.mat" "$out/c.mat" ||
  fail "the files fetched over HTTP differ"
kill "$http_pid"
wait "$http_pid" 2>/dev/null || true
ok "the same files over HTTP (a URL base)"

# The same base through the environment variable, the mirror gone: the files are kept.
mv "$mirror" "$tmp/mirror.away"
SPALLGAUGE_RECORDINGS_BASE="$mirror" "${fetch[@]}" "$out" --sources "$list/sources.csv" >"$tmp/log" 2>&1 ||
  { cat "$tmp/log" >&2; fail "a second run with every file in place failed"; }
[ "$(grep -c '^kept ' "$tmp/log")" -eq 2 ] || { cat "$tmp/log" >&2; fail "not 2 files kept"; }
mv "$tmp/mirror.away" "$mirror"
ok "files already there with their sha256 are kept, not fetched"

printf 'x' >>"$out/c.mat"
"${fetch[@]}" "$out" --sources "$list/sources.csv" --base "$mirror" >"$tmp/log" 2>&1 ||
  { cat "$tmp/log" >&2; fail "the fetch did not replace a cached file with other bytes"; }
grep -q '^replacing c.mat' "$tmp/log" && cmp -s "$out/c.mat" "$mirror/$repo/$commit/c.mat" ||
  { cat "$tmp/log" >&2; fail "c.mat was not fetched again"; }
ok "a cached file with other bytes is fetched again"

# One byte of the mirror's file changed: refused, and nothing left under its name.
rm -rf "$out"
printf '\001' | dd of="$mirror/$repo/$commit/raw data/a b.mat" bs=1 seek=5000 conv=notrunc status=none
expect_refusal "set1/a b.mat" "$tmp/log" "${fetch[@]}" "$out" --sources "$list/sources.csv" --base "$mirror"
[ ! -e "$out/set1/a b.mat" ] && [ ! -e "$out/set1/a b.mat.part" ] || fail "the refused file was left in $out"
cmp -s "$out/c.mat" "$mirror/$repo/$commit/c.mat" || fail "the good file was not fetched beside the refused one"
ok "a corrupted file is refused by its sha256 (message: $(grep -m1 "refused" "$tmp/log" | sed "s/^FAIL: //"))"

rm "$mirror/$repo/$commit/c.mat"
rm -rf "$out"
if "${fetch[@]}" "$out" --sources "$list/sources.csv" --base "$mirror" >"$tmp/log" 2>&1; then
  fail "the fetch passed with a file missing from the mirror"
fi
grep -q '^FAIL: c.mat: cannot fetch ' "$tmp/log" || { cat "$tmp/log" >&2; fail "the missing c.mat is not named"; }
ok "a file missing from the base fails, named"

echo "== 2. the project's list (recordings/) through a mirror of the recordings folder"
rec=${SPALLGAUGE_RECORDINGS:-$root/../shared/recordings}
if [ ! -d "$rec" ]; then
  if [ "${CI:-}" = true ] || [ "${CI:-}" = 1 ]; then
    fail "$rec is missing (CI=$CI): the project's list cannot be checked against the recordings"
  fi
  echo "$rec is absent (and CI is not true): part 2 left out"
  exit 0
fi
rec=$(cd "$rec" && pwd)
for f in sources.csv manifest.csv; do
  cmp "recordings/$f" "$rec/$f" || fail "recordings/$f differs from $rec/$f: copy the current list"
done
ok "recordings/sources.csv and manifest.csv equal $rec's"

mirror=$tmp/real-mirror
n=0
while IFS=$'\t' read -r path repo commit source_path; do
  mkdir -p "$(dirname "$mirror/$repo/$commit/$source_path")"
  ln -s "$rec/$path" "$mirror/$repo/$commit/$source_path"
  n=$((n + 1))
done < <(python3 -c 'import csv, sys
for r in csv.DictReader(open(sys.argv[1], newline="")):
    print("\t".join([r["path"], r["source_repo"], r["source_commit"], r["source_path"]]))' recordings/sources.csv)
out=$tmp/real-out
"${fetch[@]}" "$out" --base "$mirror" >"$tmp/log" 2>&1 || { cat "$tmp/log" >&2; fail "the fetch of the project's list failed"; }
while IFS= read -r path; do
  cmp -s "$out/$path" "$rec/$path" || fail "$path fetched differs from $rec/$path"
done < <(python3 -c 'import csv, sys
for r in csv.DictReader(open(sys.argv[1], newline="")): print(r["path"])' recordings/sources.csv)
cmp -s "$out/manifest.csv" "$rec/manifest.csv" || fail "the fetched manifest.csv differs from $rec's"
ok "the project's list fetched $n files from the mirror, each equal to $rec's"

# A corrupted copy of one recording in the mirror: refused.
IFS=$'\t' read -r path repo commit source_path < <(python3 -c 'import csv, sys
r = next(csv.DictReader(open(sys.argv[1], newline="")))
print("\t".join([r["path"], r["source_repo"], r["source_commit"], r["source_path"]]))' recordings/sources.csv)
rm "$mirror/$repo/$commit/$source_path"
cp "$rec/$path" "$mirror/$repo/$commit/$source_path"
chmod u+w "$mirror/$repo/$commit/$source_path"
printf '\377' | dd of="$mirror/$repo/$commit/$source_path" bs=1 seek=1000 conv=notrunc status=none
rm -f "$out/$path"
expect_refusal "$path" "$tmp/log" "${fetch[@]}" "$out" --base "$mirror"
[ ! -e "$out/$path" ] || fail "the refused $path was left in $out"
ok "a corrupted $path is refused by its sha256"
echo "ok: scripts/fetch-recordings.py"
