#!/usr/bin/env bash
# The firmware check: build the application for thumbv7em-none-eabihf (Cortex-M4F), run it
# under QEMU on the MPS2 boards (AN386: M4F; AN500: M7), run the same scenarios on the host,
# and print one line of figures per scenario and one for the image; exit 1 when the estimates
# differ between the three, when a run's estimate is not its scenario's truth (status ok, the
# fault's kind, the size within 2 % of the true size: a run whose detection broke counts
# fewer instructions and would pass every budget), or when a budget is missed or a figure is
# missing, in any scenario. The scenarios (firmware/src/signal.rs, scenario.rs), each run in
# both modes (fixed band, band learning) by the one image:
#   NU1007  the paper's roller bearing, outer race, 4 Hz, 1000 N, 48 kHz
#   6205    the CWRU rig's ball bearing, a 3 mm outer-race fault, 25 Hz, 1000 N, 48 kHz
# Needs
# scripts/setup-firmware.sh's packages (Debian's rustc-web, cargo-web, rust-web-src, lld,
# qemu-system-arm, binutils-arm-none-eabi).
#
# Budgets (environment variables; the defaults are the firmware's targets on the M4F at
# 48 kHz, docs/firmware.md, as raised for detection and timing apart; .ci/run and ci.yml
# hold every figure to them):
#   MAX_M4_INSTR_FIXED  instructions per sample, fixed band, each scenario     (200)
#   MAX_M4_INSTR_AUTO   instructions per sample, band learning, each scenario  (240)
#   MAX_ESTIMATE_INSTR  instructions of one estimate(), each scenario and mode (80 000)
#   MAX_RAM_BYTES       static RAM + peak stack, construction included         (24 576)
#   MAX_PROCESS_STACK   stack of the interrupt that calls process(), the larger
#                       of the two modes' in each scenario (each measured)         (3 072)
#   MAX_ESTIMATOR_FLASH flash of the estimator's code (firmware/flash.py)         (61 440)
#   MAX_FLASH_CODE      .text + vector table: the estimator, its maths, the app:
#                       the image of 2026-12 (77 836 B) with the estimator's raised
#                       budget's room (+12 288 B) on top                          (90 000)
#   MAX_PANIC_SITES     calls into core::panicking left in the image           (0)
set -euo pipefail
cd "$(dirname "$0")"
root=$(cd .. && pwd)

: "${MAX_M4_INSTR_FIXED:=200}"
: "${MAX_M4_INSTR_AUTO:=240}"
: "${MAX_ESTIMATE_INSTR:=80000}"
: "${MAX_RAM_BYTES:=24576}"
: "${MAX_PROCESS_STACK:=3072}"
: "${MAX_ESTIMATOR_FLASH:=61440}"
: "${MAX_FLASH_CODE:=90000}"
: "${MAX_PANIC_SITES:=0}"

# Debian's rustc 1.96 with the library sources (rust-web-src) builds core for the target
# (-Zbuild-std, allowed on a stable compiler by RUSTC_BOOTSTRAP); rustup is not used here.
deb_rustc=$(dpkg -L rustc-web 2>/dev/null | grep -m1 '/bin/rustc$' || true)
deb_cargo=$(dpkg -L cargo-web 2>/dev/null | grep -m1 '/bin/cargo$' || true)
[ -x "$deb_rustc" ] && [ -x "$deb_cargo" ] || {
  echo "FAIL: Debian's rustc-web/cargo-web not found: run scripts/setup-firmware.sh" >&2
  exit 1
}
for tool in qemu-system-arm arm-none-eabi-size arm-none-eabi-objdump; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool not found: run scripts/setup-firmware.sh" >&2; exit 1; }
done
unset RUSTFLAGS CARGO_ENCODED_RUSTFLAGS
export CARGO_TARGET_DIR=${FIRMWARE_TARGET_DIR:-$root/firmware/target}

echo "building the image (thumbv7em-none-eabihf, opt-level 2, LTO)"
RUSTC=$deb_rustc RUSTC_BOOTSTRAP=1 "$deb_cargo" build --release --locked -q \
  -Zbuild-std=core,compiler_builtins -Zbuild-std-features=compiler-builtins-mem
bin=$CARGO_TARGET_DIR/thumbv7em-none-eabihf/release/spallgauge-firmware
# The same image with estimator-core's optional `defmt` and `serde` features on: its flash
# and panic sites are held to the same budgets (the derives are trait impls; unused, the
# linker drops them).
echo "building it again with estimator-core's defmt and serde features"
CARGO_TARGET_DIR=$CARGO_TARGET_DIR/features RUSTC=$deb_rustc RUSTC_BOOTSTRAP=1 "$deb_cargo" build \
  --release --locked -q --features defmt,serde \
  -Zbuild-std=core,compiler_builtins -Zbuild-std-features=compiler-builtins-mem
bin_features=$CARGO_TARGET_DIR/features/thumbv7em-none-eabihf/release/spallgauge-firmware

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# -icount shift=0: 1 ns of virtual time per instruction (instr.rs counts with it);
# sleep=off: an idle wfi jumps to the next interrupt instead of waiting in real time.
emulate() {
  timeout 600 qemu-system-arm -machine "$1" -cpu "$2" -nographic -monitor none \
    -semihosting-config enable=on,target=native -icount shift=0,sleep=off \
    -kernel "$bin" >"$tmp/$1.out" 2>&1 || {
    echo "FAIL: the image failed on $1 ($2):" >&2
    cat "$tmp/$1.out" >&2
    exit 1
  }
}
echo "running on mps2-an386 (Cortex-M4F) and mps2-an500 (Cortex-M7)"
emulate mps2-an386 cortex-m4
emulate mps2-an500 cortex-m7
cat "$tmp/mps2-an386.out"

echo "running the same scenarios on the host"
(cd host && cargo run --release --locked -q --target "$(rustc -vV | sed -n 's/^host: //p')") >"$tmp/host.out"

# The scenarios, in the image's order (signal.rs, Scenario::ALL): each must print its
# estimates, truth and figures.
scenarios=(NU1007 6205)
modes=(fixed auto)

status=0
bit_identical=yes
# Every run's estimate must be there to compare (two empty outputs are equal).
want=$((${#scenarios[@]} * ${#modes[@]}))
if [ "$(grep -c '^estimate ' "$tmp/host.out")" -ne "$want" ]; then
  echo "FAIL: the host run printed $(grep -c '^estimate ' "$tmp/host.out") estimate lines, $want expected" >&2
  bit_identical=no
  status=1
fi
for board in mps2-an386 mps2-an500; do
  if ! diff <(grep '^estimate ' "$tmp/host.out") <(grep '^estimate ' "$tmp/$board.out") >"$tmp/diff"; then
    echo "FAIL: the estimate on $board differs from the host's:" >&2
    cat "$tmp/diff" >&2
    bit_identical=no
    status=1
  fi
done

# The measured runs must measure what the scenario holds: each run's estimate on the M4F
# (bit for bit the host's and the M7's, above) is `ok`, of the truth's kind, and its size
# within SIZE_TOLERANCE of the truth the host prints for its scenario (the size whose table
# interval at the scenario's load and speed is the signal's dual-impulse interval,
# host/src/main.rs). 2 %: the estimator tests' tolerance at 48 kHz
# (estimator::tests::decimated_detection_matches_full_rate).
size_tolerance=0.02
# accuracy <scenario>: check both modes' estimates against the scenario's truth; prints the
# scenario's accuracy summary, sets status=1 on a miss.
accuracy() {
  local sc=$1 truth_line truth_kind truth_size mode line st kind bits size err parts=()
  truth_line=$(grep -m1 "^truth $sc: " "$tmp/host.out" || true)
  truth_kind=$(sed -n 's/^truth [^:]*: kind=\([A-Za-z]*\) .*/\1/p' <<<"$truth_line")
  truth_size=$(sed -n 's/^truth [^:]*: .* size_m=\([0-9.e+-]*\)$/\1/p' <<<"$truth_line")
  if [ -z "$truth_kind" ] || [ -z "$truth_size" ]; then
    echo "FAIL: $sc: the host run printed no truth line (kind and size_m): '$truth_line'" >&2
    status=1
  fi
  for mode in "${modes[@]}"; do
    line=$(grep -m1 "^estimate $sc $mode: " "$tmp/mps2-an386.out" || true)
    st=$(sed -n 's/.* status=\([a-z_]*\) .*/\1/p' <<<"$line")
    kind=$(sed -n 's/.* kind=\([A-Za-z-]*\) .*/\1/p' <<<"$line")
    bits=$(sed -n 's/.* size_m=\([0-9a-f]\{8\}\) .*/\1/p' <<<"$line")
    size=""
    [ -z "$bits" ] ||
      size=$(python3 -c 'import struct, sys; print(repr(struct.unpack(">f", bytes.fromhex(sys.argv[1]))[0]))' "$bits")
    if [ "$st" != ok ] || [ "$kind" != "$truth_kind" ] || [ -z "$size" ] || [ -z "$truth_size" ] ||
      ! awk -v s="$size" -v t="$truth_size" -v tol="$size_tolerance" 'BEGIN { d = s - t; if (d < 0) d = -d; exit !(d <= tol * t) }'; then
      echo "FAIL: $sc: the $mode run's estimate is not the scenario's truth: status=${st:-?} kind=${kind:-?}" \
        "size_m=${size:--} (want status=ok kind=$truth_kind size_m=$truth_size within $size_tolerance)" >&2
      status=1
    fi
    err=$(awk -v s="${size:-0}" -v t="${truth_size:-0}" 'BEGIN { if (s > 0 && t > 0) printf "%+.2f %%", 100 * (s - t) / t; else print "-" }')
    parts+=("$mode status=${st:-?} kind=${kind:-?} size_m=${size:--} ($err)")
  done
  echo "accuracy $sc: ${parts[*]}; truth kind=$truth_kind size_m=$truth_size (within $size_tolerance)"
}
for sc in "${scenarios[@]}"; do
  accuracy "$sc"
done

# figure <scenario> <mode> <key>: a value from the M4F's `figures <scenario> <mode>:` line.
figure() { sed -n "s/^figures $1 $2:.* $3=\([0-9]*\).*/\1/p" "$tmp/mps2-an386.out"; }
grep -q '^calibration: spin 200000 instructions counted as 200000$' "$tmp/mps2-an386.out" || {
  echo "FAIL: the instruction counter is off (calibration line above)" >&2
  status=1
}
# per_sample <scenario> <mode>: process()'s instructions per sample, or nothing (which
# budget() fails) if a figure is missing.
per_sample() {
  local i n
  i=$(figure "$1" "$2" process_instr)
  n=$(figure "$1" "$2" samples)
  [[ "$i" =~ ^[0-9]+$ && "$n" =~ ^[1-9][0-9]*$ ]] || return 0
  awk -v i="$i" -v n="$n" 'BEGIN { printf "%.1f", i / n }'
}
# max_of <figure...>: the largest, or nothing (which budget() fails) if one is missing or
# not a number: one mode's figure alone must not stand for both.
max_of() {
  local v
  for v in "$@"; do [[ "$v" =~ ^[0-9]+$ ]] || return 0; done
  printf '%s\n' "$@" | sort -n | tail -1
}
peak_stack=$(sed -n 's/^figures peak: peak_stack=\([0-9]*\)$/\1/p' "$tmp/mps2-an386.out")
read -r data bss < <(arm-none-eabi-size -A "$bin" | awk '$1 == ".data" { d = $2 } $1 == ".bss" { b = $2 } END { print d + 0, b + 0 }')
static_ram=$((data + bss))
flash_code=$(arm-none-eabi-size -A "$bin" | awk '$1 == ".text" || $1 == ".vector_table" { s += $2 } END { print s }')
# .text by the source of each instruction: estimator-core (with what is inlined into it),
# libm, compiler-builtins, the application, the rest.
flash_parts=$(python3 flash.py "$bin")
estimator_flash=$(sed -n 's/.*estimator=\([0-9]*\).*/\1/p' <<<"$flash_parts")
# Calls into core::panicking, or into a function that only exists to call it (a
# `*_fail`, `panic_*` wrapper such as `copy_from_slice`'s length check), from the rest of
# the image: each is a check the compiler kept. `panics <image> <out>` lists their callers.
panics() {
  arm-none-eabi-objdump -d --no-show-raw-insn -C "$1" >"$tmp/dis"
  awk '/^[0-9a-f]+ <.*>:$/ { f = $0; sub(/^[0-9a-f]+ </, "", f); sub(/>:$/, "", f) }
       /\tb(l|\.w)?\t.*<core::panicking::/ && f !~ /^core::panicking::/ { print f }' "$tmp/dis" |
    sort -u >"$tmp/callers"
  awk -v callers="$tmp/callers" '
    BEGIN { while ((getline l < callers) > 0) wrap[l] = (l ~ /(_fail|panic_[a-z_]*)$/) }
    /^[0-9a-f]+ <.*>:$/ { f = $0; sub(/^[0-9a-f]+ </, "", f); sub(/>:$/, "", f) }
    /\tb(l|\.w)?\t/ && f !~ /^core::panicking::/ && !wrap[f] {
      t = $0; sub(/.*</, "", t); sub(/(\+0x[0-9a-f]+)?>.*/, "", t)
      if (t ~ /^core::panicking::/ || wrap[t]) print f
    }' "$tmp/dis" >"$2"
}
panics "$bin" "$tmp/panics"
panic_sites=$(wc -l <"$tmp/panics")
panics "$bin_features" "$tmp/panics_features"
panic_sites_features=$(wc -l <"$tmp/panics_features")
estimator_flash_features=$(python3 flash.py "$bin_features" | sed -n 's/.*estimator=\([0-9]*\).*/\1/p')

over() { awk -v v="$1" -v m="$2" 'BEGIN { exit !(v > m) }'; }
budget() { # budget <name> <value> <max>: a missing or malformed figure fails too
  if ! [[ "$2" =~ ^[0-9]+(\.[0-9]+)?$ ]]; then
    echo "FAIL: $1 = '$2' is not a measured figure" >&2
    status=1
  elif over "$2" "$3"; then
    echo "FAIL: $1 = $2 exceeds $3" >&2
    status=1
  fi
}
# Each scenario's figures, one line each, and its budgets: both modes' instructions per
# sample, the larger of the two modes' estimate() and interrupt stack.
for sc in "${scenarios[@]}"; do
  fixed=$(per_sample "$sc" fixed)
  auto=$(per_sample "$sc" auto)
  estimate_instr=$(max_of "$(figure "$sc" fixed estimate_instr)" "$(figure "$sc" auto estimate_instr)")
  process_stack=$(max_of "$(figure "$sc" fixed process_stack)" "$(figure "$sc" auto process_stack)")
  echo "firmware $sc: m4_instr_per_sample_fixed=$fixed m4_instr_per_sample_auto=$auto" \
    "estimate_instr=$estimate_instr process_stack_bytes=$process_stack"
  budget "$sc m4_instr_per_sample_fixed" "$fixed" "$MAX_M4_INSTR_FIXED"
  budget "$sc m4_instr_per_sample_auto" "$auto" "$MAX_M4_INSTR_AUTO"
  budget "$sc estimate_instr" "$estimate_instr" "$MAX_ESTIMATE_INSTR"
  budget "$sc process_stack_bytes" "$process_stack" "$MAX_PROCESS_STACK"
done
# The image's: one image runs every scenario (the peak stack is the deepest of them all).
echo "firmware image: peak_stack_bytes=$peak_stack static_ram_bytes=$static_ram" \
  "estimator_flash_bytes=$estimator_flash flash_code_bytes=$flash_code" \
  "panic_sites=$panic_sites bit_identical=$bit_identical"
echo "flash by source (bytes of .text): $flash_parts"
echo "with estimator-core's defmt and serde features: estimator_flash_bytes=$estimator_flash_features" \
  "panic_sites=$panic_sites_features"
# The sum's parts are figures of their own (an empty one would count as 0 in it).
budget static_ram_bytes "$static_ram" "$MAX_RAM_BYTES"
budget peak_stack_bytes "$peak_stack" "$MAX_RAM_BYTES"
budget static_ram+peak_stack "$((static_ram + ${peak_stack:-0}))" "$MAX_RAM_BYTES"
budget estimator_flash_bytes "$estimator_flash" "$MAX_ESTIMATOR_FLASH"
budget flash_code_bytes "$flash_code" "$MAX_FLASH_CODE"
budget panic_sites "$panic_sites" "$MAX_PANIC_SITES"
budget estimator_flash_bytes_with_features "$estimator_flash_features" "$MAX_ESTIMATOR_FLASH"
budget panic_sites_with_features "$panic_sites_features" "$MAX_PANIC_SITES"
if [ "$panic_sites" -gt 0 ]; then
  echo "panic call sites (function: count):"
  sort "$tmp/panics" | uniq -c | sed 's/^/  /'
fi
exit $status
