#!/usr/bin/env bash
# Run every cargo-fuzz target for a bounded time.
#
#   bash fuzz/run.sh [SECONDS] [TARGET...]     (default: 60 s each, all targets)
#
# Prints the executions per target, exits non-zero if any target failed: it crashed (panic,
# abort, out-of-memory, timeout), did not build, or ran no input (0 executions, or no count
# in its log: a target that fuzzes nothing must not pass). Needs the nightly toolchain
# (`cargo +nightly`); without it the run fails with a message (CI fuzzes, README). Installs
# cargo-fuzz from crates.io if missing.
#
# Each target runs as one libFuzzer process (one job, one worker: the machine's cores are
# shared), reniced, starting from the committed seeds in fuzz/corpus/<target>/ plus what
# earlier runs kept in fuzz/work/<target>/ (git-ignored). Crash inputs go to
# fuzz/artifacts/<target>/; reproduce one with
#   cargo +nightly fuzz run -s none -a <target> fuzz/artifacts/<target>/<file>
#
# Built with `-s none` (no AddressSanitizer: the crates forbid unsafe code, and ASan halves
# the throughput) and `-a` (debug assertions and overflow checks on, so arithmetic overflow
# is found as a panic too). The estimator target is also built with `--no-trace-compares`:
# its input is numbers and sample streams, not magic values, and comparison tracing made
# it 2.4x slower (880 vs 2100 executions/s on one core); the two parsers keep it.
#
# Environment: FUZZ_NICE (default 10), FUZZ_RSS_MB (default 2048), FUZZ_TIMEOUT_S (per
# input, default 10).
set -euo pipefail

secs="${1:-60}"
if [ "$#" -gt 0 ]; then shift; fi
# At least 1 s: libFuzzer's -max_total_time=0 means no limit.
case "$secs" in
'' | *[!0-9]* | 0)
    echo "usage: $0 [SECONDS] [TARGET...]   (SECONDS a whole number >= 1)" >&2
    exit 2
    ;;
esac

here="$(cd "$(dirname "$0")" && pwd)"
cd "$here" || exit 2

targets=("$@")
if [ "${#targets[@]}" -eq 0 ]; then
    targets=(table_from_bytes estimator recordings)
fi

if ! cargo +nightly --version >/dev/null 2>&1; then
    echo "FAIL: fuzz: no nightly Rust toolchain here (cargo +nightly fails); cargo-fuzz needs nightly" >&2
    exit 1
fi

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "fuzz: cargo-fuzz not found, installing it from crates.io (takes a few minutes)"
    if ! cargo install cargo-fuzz --locked; then
        echo "fuzz: FAILED: could not install cargo-fuzz" >&2
        exit 1
    fi
fi

nice_level="${FUZZ_NICE:-10}"
flags=(-s none -a)

# Extra build flags of a target (see above).
target_flags() {
    case "$1" in
    estimator) echo --no-trace-compares ;;
    esac
}

passed=0
failed=0
total_execs=0
for t in "${targets[@]}"; do
    mkdir -p "work/$t" "artifacts/$t"
    log="work/$t.log"
    seeds=()
    if [ -d "corpus/$t" ]; then seeds=("corpus/$t"); fi
    # shellcheck disable=SC2207
    tflags=($(target_flags "$t"))
    echo "fuzz: $t: building (nightly, release, debug assertions ${tflags[*]})"
    if ! nice -n "$nice_level" cargo +nightly fuzz build "${flags[@]}" "${tflags[@]}" "$t"; then
        echo "fuzz: $t: BUILD FAILED" >&2
        failed=$((failed + 1))
        continue
    fi
    echo "fuzz: $t: running for ${secs} s"
    rc=0
    nice -n "$nice_level" cargo +nightly fuzz run "${flags[@]}" "${tflags[@]}" "$t" "work/$t" "${seeds[@]+"${seeds[@]}"}" -- \
        -max_total_time="$secs" -timeout="${FUZZ_TIMEOUT_S:-10}" \
        -rss_limit_mb="${FUZZ_RSS_MB:-2048}" -print_final_stats=1 >"$log" 2>&1 || rc=$?
    # libFuzzer's count: `Done N runs in S second(s)`, else the final stats' executed units.
    runs="$(grep -aoE 'Done [0-9]+ runs' "$log" | tail -n 1 | grep -oE '[0-9]+' || true)"
    if [ -z "$runs" ]; then
        runs="$(grep -aoE 'stat::number_of_executed_units: *[0-9]+' "$log" | tail -n 1 | grep -oE '[0-9]+$' || true)"
    fi
    total_execs=$((total_execs + ${runs:-0}))
    if [ "$rc" -eq 0 ] && [ "${runs:-0}" -eq 0 ]; then
        echo "fuzz: $t: FAILED: ${runs:-no count of} executions in ${secs} s (it fuzzed nothing); log $here/$log" >&2
        tail -n 5 "$log" >&2
        failed=$((failed + 1))
    elif [ "$rc" -eq 0 ]; then
        echo "fuzz: $t: ok, $runs executions in ${secs} s"
        passed=$((passed + 1))
    elif grep -aq "error: could not compile" "$log"; then
        echo "fuzz: $t: BUILD FAILED (exit $rc); log $here/$log" >&2
        grep -aE "^error" "$log" | head -n 10 >&2 || true
        failed=$((failed + 1))
    else
        echo "fuzz: $t: CRASH (exit $rc) after ${runs:-0} executions; log $here/$log" >&2
        grep -aE "panicked at|ERROR: libFuzzer|SUMMARY|Test unit written to|^Output of" "$log" | head -n 20 >&2 || true
        grep -aA 30 "panicked at" "$log" | grep -aE '^ *[0-9]+: |at ' | head -n 30 >&2 || true
        failed=$((failed + 1))
    fi
done

echo "fuzz: $total_execs executions in all"
echo "fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
