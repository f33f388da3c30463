#!/usr/bin/env bash
# Instructions per sample of Estimator::process, counted by callgrind (valgrind must be
# installed; nothing else is). Usage: scripts/callgrind.sh [seconds]   (default 10; at least
# 5, the shortest in which every mode reaches an estimate, which is checked: see below)
#
# The driver (estimator-core/examples/callgrind_driver.rs) generates a deterministic 48 kHz
# synthetic recording (dual impulses at BPFO + noise) of one of the firmware's two scenarios
# (NU1007: roller bearing, 4 Hz, 1000 N; 6205: ball bearing, 3 mm outer fault, 25 Hz,
# 1000 N) and feeds it to Estimator::process in 10 ms blocks from one non-inlined function,
# `run`. Two independent counts of the processing
# alone, which must agree:
#   toggle  callgrind --toggle-collect on `run` (only instructions executed inside it)
#   diff    total(mode) − total(gen), where `gen` builds the signal and estimator only
# Modes: fixed = fixed 3–6 kHz band (steady state), auto = automatic band selection (1 s
# kurtogram learning, then steady state), both with per-pulse work (timing, history); long =
# the same fault at 1 Hz, fixed band, where the default capture cannot hold the table's
# longest interval and captures in cells (a long capture; its baseline is gen-long);
# ball-fixed (fixed 3–7 kHz band) and ball-auto = the 6205 scenario (its baseline gen-ball).
# Every measured run must also measure: its estimate (the driver's output line) is status Ok,
# kind Outer (the pulses come at BPFO) and its size within 2 % of the true size, the size whose
# table interval at the run's load and speed is the signal's dual-impulse interval
# (tests/examples/size_truth.rs; the scenarios' parameters are read from
# estimator-core/benches/common/mod.rs): a run whose detection broke would count fewer
# instructions and pass any budget.
# Exit status 1 if the two counts disagree by > 2 %, if a run's estimate is not its truth, or
# if MAX_INSTR_PER_SAMPLE is set and a mode of the NU1007 scenario exceeds it, or
# MAX_BALL_INSTR_PER_SAMPLE and one of the 6205's (CI regression guards, e.g.
# MAX_INSTR_PER_SAMPLE=150 MAX_BALL_INSTR_PER_SAMPLE=170).
set -euo pipefail
cd "$(dirname "$0")/.."

secs=${1:-10}
command -v valgrind >/dev/null || { echo "valgrind not found" >&2; exit 1; }
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target}
cargo build --release -q -p estimator-core --example callgrind_driver
cargo build --release -q -p spallgauge-tests --example size_truth
bin=$CARGO_TARGET_DIR/release/examples/callgrind_driver
truth_bin=$CARGO_TARGET_DIR/release/examples/size_truth

# The driver's scenarios (benches/common/mod.rs): their tables, loads, speeds and intervals. A
# constant that cannot be read fails the run (the signal was redefined: update this).
common=estimator-core/benches/common/mod.rs
constant() { # constant <NAME>: the value of `pub const NAME: f32|f64 = <value>;`
  local v
  v=$(sed -n "s/^pub const $1: f[0-9]* = \([0-9.e+-]*\);.*/\1/p" "$common")
  [ -n "$v" ] || { echo "FAIL: $common: no constant $1 (the scenario changed?)" >&2; exit 1; }
  echo "$v"
}
table_of() { # table_of <STATIC>: the path of `pub static STATIC: &[u8] = include_bytes!(...)`
  local t
  t=$(sed -n "s|^pub static $1: &\\[u8\\] = include_bytes!(\"../../../\\(.*\\)\");|\\1|p" "$common")
  [ -f "$t" ] || { echo "FAIL: $common: no $1 include_bytes! (the scenario changed?)" >&2; exit 1; }
  echo "$t"
}
table=$(table_of TABLE)
ball_table=$(table_of BALL_TABLE)
for expr in "1.0 / BPFO_HZ, INTERVAL_S" "scale / BPFO_HZ, scale * INTERVAL_S" "let scale = f64::from(SHAFT_HZ / SLOW_SHAFT_HZ);" \
  "1.0 / BALL_BPFO_HZ, BALL_INTERVAL_S"; do
  grep -qF "$expr" "$common" || { echo "FAIL: $common: no '$expr' (the scenario changed?)" >&2; exit 1; }
done
load_n=$(constant LOAD_N)
shaft_hz=$(constant SHAFT_HZ)
slow_hz=$(constant SLOW_SHAFT_HZ)
interval_s=$(constant INTERVAL_S)
slow_interval_s=$(awk -v t="$interval_s" -v f="$shaft_hz" -v s="$slow_hz" 'BEGIN { printf "%.17g", t * f / s }')
truth_fast=$("$truth_bin" "$table" outer "$load_n" "$shaft_hz" "$interval_s")
truth_slow=$("$truth_bin" "$table" outer "$load_n" "$slow_hz" "$slow_interval_s")
truth_ball=$("$truth_bin" "$ball_table" outer "$(constant BALL_LOAD_N)" "$(constant BALL_SHAFT_HZ)" "$(constant BALL_INTERVAL_S)")
size_tolerance=0.02 # the estimator tests' tolerance at 48 kHz (decimated_detection_matches_full_rate)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# count <tag> <callgrind options...> -- <driver args...>: prints the collected Ir.
count() {
  local tag=$1; shift
  local opts=()
  while [ "$1" != "--" ]; do opts+=("$1"); shift; done
  shift
  valgrind --tool=callgrind --callgrind-out-file="$tmp/$tag.out" --log-file="$tmp/$tag.log" \
    "${opts[@]}" "$bin" "$@" >"$tmp/$tag.stdout"
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$tmp/$tag.log"
}

samples=$(awk -v s="$secs" 'BEGIN { printf "%d", s * 48000 }')
gen=$(count gen -- gen "$secs")
gen_long=$(count gen-long -- gen-long "$secs")
gen_ball=$(count gen-ball -- gen-ball "$secs")
printf '%-10s %12s %12s %10s %10s   %s\n' mode "Ir toggle" "Ir diff" "instr/smp" "(diff)" "driver output"
status=0
declare -A per_sample=()
for mode in fixed auto long ball-fixed ball-auto; do
  tog=$(count "$mode-t" --toggle-collect='*callgrind_driver::run*' -- "$mode" "$secs")
  tot=$(count "$mode" -- "$mode" "$secs")
  base=$gen
  [ "$mode" = long ] && base=$gen_long
  [[ "$mode" == ball-* ]] && base=$gen_ball
  diff=$((tot - base))
  awk -v m="$mode" -v t="$tog" -v d="$diff" -v n="$samples" -v out="$(cat "$tmp/$mode.stdout")" 'BEGIN {
    printf "%-10s %12d %12d %10.1f %10.1f   %s\n", m, t, d, t / n, d / n, out
    if (t <= 0 || (t - d) / t > 0.02 || (d - t) / t > 0.02) exit 1 }' || {
    echo "FAIL: the two counts disagree by more than 2 % (or toggle-collect matched nothing)" >&2
    status=1
  }
  # The estimate of the counted run: `status Ok, kind Some(Outer), ... size Some(<m>) m`.
  # Each mode's truth, named: a mode added to the loop without one fails here.
  case $mode in
  fixed | auto) truth=$truth_fast ;;
  long) truth=$truth_slow ;;
  ball-fixed | ball-auto) truth=$truth_ball ;;
  *) echo "FAIL: $mode: no true size known for this mode (add it above)" >&2; exit 1 ;;
  esac
  out=$(cat "$tmp/$mode.stdout")
  st=$(sed -n 's/.*, status \([A-Za-z]*\),.*/\1/p' <<<"$out")
  kind=$(sed -n 's/.*, kind Some(\([A-Za-z]*\)),.*/\1/p' <<<"$out")
  size=$(sed -n 's/.*, size Some(\([0-9.e+-]*\)) m,.*/\1/p' <<<"$out")
  if [ "$st" != Ok ] || [ "$kind" != Outer ] || [ -z "$size" ] ||
    ! awk -v s="$size" -v t="$truth" -v tol="$size_tolerance" 'BEGIN { d = s - t; if (d < 0) d = -d; exit !(d <= tol * t) }'; then
    echo "FAIL: $mode: the measured run's estimate is not its truth: status ${st:-?}, kind ${kind:-?}," \
      "size ${size:--} m (want Ok, Outer, $truth m within $size_tolerance)" >&2
    status=1
  fi
  per_sample[$mode]=$(awk -v t="$tog" -v n="$samples" 'BEGIN { printf "%.1f", t / n }')
  # The NU1007's modes are held to MAX_INSTR_PER_SAMPLE, the 6205's to
  # MAX_BALL_INSTR_PER_SAMPLE (its own guard: the M4F's 200 / 240 over the ratio of M4F to
  # x86-64 instructions measured on it, 1.4-1.5; docs/cost.md).
  case $mode in
  ball-*) budget_var=MAX_BALL_INSTR_PER_SAMPLE ;;
  *) budget_var=MAX_INSTR_PER_SAMPLE ;;
  esac
  budget=${!budget_var:-}
  if [ -n "$budget" ] &&
    ! awk -v t="$tog" -v n="$samples" -v m="$budget" 'BEGIN { exit !(t / n <= m) }'; then
    echo "FAIL: $mode instr/smp ${per_sample[$mode]} exceeds $budget_var=$budget" >&2
    status=1
  fi
done
echo "($samples samples = $secs s at 48 kHz; instr/smp includes per-pulse work; goal <= 150)"
echo "(true sizes: fixed and auto $truth_fast m, long $truth_slow m, ball-fixed and ball-auto $truth_ball m; each run's within $size_tolerance)"
echo "callgrind NU1007: instr_per_sample_fixed=${per_sample[fixed]} instr_per_sample_auto=${per_sample[auto]} instr_per_sample_long=${per_sample[long]}"
echo "callgrind 6205: instr_per_sample_fixed=${per_sample[ball-fixed]} instr_per_sample_auto=${per_sample[ball-auto]}"
exit $status
