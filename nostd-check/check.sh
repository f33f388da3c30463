#!/usr/bin/env bash
# no_std link check of estimator-core (see README.md). Needs only the Rust toolchain.
set -euo pipefail
cd "$(dirname "$0")"

# 1. No dependency of estimator-core has a std/alloc feature enabled (firmware's view:
#    this crate is its own workspace, so features are not unified with table-gen & co).
if cargo tree --locked -e normal,features | grep -E 'feature "(std|alloc)"'; then
  echo "FAIL: a dependency of estimator-core enables std/alloc (above)" >&2
  exit 1
fi

# 2. Build the #![no_std] #![no_main] binary with -nostartfiles -nostdlib -static (a std
#    crate anywhere is a compile error, E0152; anything needing libc is a link error) and
#    run it: it exits 0 when the estimator processed the embedded recording.
cargo run --release --locked -q
echo "ok: estimator-core links and runs without std, libc or a C runtime"
