#!/usr/bin/env bash
# Profile the firmware image under QEMU (Cortex-M4F, MPS2 AN386): where its instructions
# go, per function and per estimator-core source line, and estimate()'s split. Run
# firmware/check.sh first (it builds the image). The execution log is ≈ 1.7 GB, in a
# temporary folder removed at the end; the run takes a few minutes.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${FIRMWARE_TARGET_DIR:-$root/firmware/target}/thumbv7em-none-eabihf/release/spallgauge-firmware
[ -x "$bin" ] || { echo "FAIL: no image at $bin: run firmware/check.sh first" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none \
  -semihosting-config enable=on,target=native -icount shift=0,sleep=off -kernel "$bin" \
  -d in_asm,exec,nochain -D "$tmp/exec.log" >"$tmp/out" 2>&1
# Every scenario's and mode's samples (the `figures` lines).
samples=$(sed -n 's/^figures [A-Za-z0-9-]* [a-z]*: samples=\([0-9]*\).*/\1/p' "$tmp/out" | awk '{ s += $1 } END { print s }')
python3 "$root/firmware/profile.py" "$tmp/exec.log" "$bin" "$samples" "$@"
