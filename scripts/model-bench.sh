#!/usr/bin/env bash
# Cost of the model, measured side by side in one run (docs/cost.md, "The model"):
#   - `table-gen simulate` of 1 s (NU1007, outer 0.48 mm, 1000 N, 4 Hz) written to a WAV, as a
#     whole process, best of N, against the NumPy reference model's seconds per simulated second;
#   - `table-gen build tables/NU1007.toml` on 1 and 2 threads, best of N, bytes compared with the
#     committed table;
#   - callgrind instructions of the 1 s simulate (if valgrind is installed).
# Usage: scripts/model-bench.sh [N]   (N repetitions, default 5)
# BASE=/path/to/other/table-gen runs the same figures for a second binary (e.g. an older build),
# with the bearing files of BASE_TABLES (default tables/; an older build needs its own).
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-5}
: "${CARGO_TARGET_DIR:=target}"
cargo build --release -q -p table-gen
NEW="$CARGO_TARGET_DIR/release/table-gen"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
NUMPY=../shared/reference/numpy-model/bench.py
[ -f "$NUMPY" ] || NUMPY=/work/shared/reference/numpy-model/bench.py

best() { # best wall-clock seconds of N runs of "$@"
  python3 - "$N" "$@" <<'EOF'
import subprocess, sys, time
n, cmd = int(sys.argv[1]), sys.argv[2:]
best = float("inf")
for _ in range(n):
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    best = min(best, time.perf_counter() - t)
print(f"{best:.4f}")
EOF
}

figures() { # label binary tables-dir
  local sim b1 b2 same
  sim=$(best "$2" simulate --bearing "$3/NU1007.toml" --duration-s 1 --out "$TMP/x.wav" --json)
  b1=$(best "$2" build "$3/NU1007.toml" --out-dir "$TMP" --threads 1 -q)
  cmp -s "$TMP/NU1007.tbl" "$3/NU1007.tbl" && same=identical || same=differs
  b2=$(best "$2" build "$3/NU1007.toml" --out-dir "$TMP" --threads 2 -q)
  cmp -s "$TMP/NU1007.tbl" "$3/NU1007.tbl" || same=differs
  echo "$1: simulate 1 s + WAV ${sim} s; NU1007 build 1 thread ${b1} s, 2 threads ${b2} s (bytes vs committed: ${same})"
  SIM_S=$sim
}

if [ -n "${BASE:-}" ]; then figures base "$BASE" "${BASE_TABLES:-tables}"; BASE_SIM=$SIM_S; fi
figures new "$NEW" tables
NP=$(python3 "$NUMPY" | awk '{print $1}')
echo "NumPy reference: ${NP} s per simulated second"
python3 -c "print(f'simulate vs NumPy: {float(\"$NP\") / float(\"$SIM_S\"):.0f}x')"
if [ -n "${BASE:-}" ]; then
  python3 -c "print(f'base simulate vs NumPy: {float(\"$NP\") / float(\"$BASE_SIM\"):.0f}x')"
fi
"$NEW" simulate --duration-s 1 --json | python3 -c \
  'import json,sys; d=json.load(sys.stdin); print("steps over 1 s:", d["steps"], "passages:", d["passages"])'
if command -v valgrind >/dev/null; then
  count_ir() { # binary tables-dir
    valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.out" "$1" simulate \
      --bearing "$2/NU1007.toml" --duration-s 1 --out "$TMP/x.wav" --json 2>&1 >/dev/null |
      awk '/Collected/ {print $4}'
  }
  [ -n "${BASE:-}" ] && echo "base: $(count_ir "$BASE" "${BASE_TABLES:-tables}") instructions for the 1 s simulate (whole process)"
  echo "new: $(count_ir "$NEW" tables) instructions for the 1 s simulate (whole process)"
fi
