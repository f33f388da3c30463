#!/usr/bin/env bash
# The Python step of CI, shared by .ci/run and .github/workflows/ci.yml (job `python`), so the
# two cannot drift:
#
#   bash .ci/python.sh WORKDIR
#
# 1. builds the abi3 wheel (one wheel for CPython >= 3.9) with `maturin build --release` in the
#    build venv WORKDIR/venv (created here unless it exists; .ci/run's actionlint step reuses
#    it), into CARGO_TARGET_DIR (default: the workspace's target/, which reuses the
#    dependencies the workspace compiled), and runs clippy on python/Cargo.toml;
# 2. installs the wheel (with its `test` extra, binaries only) into the fresh venv
#    WORKDIR/venv-wheel with PATH set to that venv's bin alone (checked: no cargo, rustc,
#    rustup or maturin);
# 3. runs the README's one-liner there from a directory outside the checkout and compares its
#    size with `firmware-sim run` on the same recording;
# 4. runs pytest from outside the checkout against the installed package (the tests compare
#    with the CLI through `cargo run`: cargo is on PATH for pytest, after the install).
#
# Without ../shared/recordings and with CI other than `true`, the tests that read it are left
# out with a message (the Rust tests' rule); under CI=true they fail.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
[ $# -eq 1 ] || { echo "usage: $0 WORKDIR" >&2; exit 2; }
mkdir -p "$1"
work=$(cd "$1" && pwd)
start=$SECONDS
pip_q=(-q --disable-pip-version-check)

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"
venv="$work/venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
# maturin pinned (within pyproject.toml's build-system range), as wheels.yml pins it.
# MATURIN_VERSION may be given with a leading v, as wheels.yml gives it.
maturin_version=${MATURIN_VERSION:-1.16.0}
"$venv/bin/python" -m pip install "${pip_q[@]}" "maturin==${maturin_version#v}"
"$venv/bin/maturin" --version

echo "-- [$((SECONDS - start)) s] build the wheel (maturin build --release)"
rm -rf "$work/wheels"
"$venv/bin/maturin" build --release --locked -m python/Cargo.toml -i "$venv/bin/python" \
  --out "$work/wheels"
wheels=("$work"/wheels/spallgauge-*.whl)
[ ${#wheels[@]} -eq 1 ] && [ -f "${wheels[0]}" ] || { echo "FAIL: expected one wheel in $work/wheels" >&2; exit 1; }
wheel=${wheels[0]}
case "$(basename "$wheel")" in
  *-cp39-abi3-*.whl) echo "ok: $(basename "$wheel") (abi3, CPython >= 3.9)" ;;
  *) echo "FAIL: $(basename "$wheel") is not a cp39-abi3 wheel" >&2; exit 1 ;;
esac

PYO3_PYTHON="$venv/bin/python" \
  cargo clippy --manifest-path python/Cargo.toml --locked --release -- -D warnings

echo "-- [$((SECONDS - start)) s] install the wheel into a fresh venv, no cargo on PATH"
cargo_bin=$(dirname "$(command -v cargo)")
wvenv="$work/venv-wheel"
rm -rf "$wvenv"
python3 -m venv "$wvenv"
# The venv's bin alone: Debian's cargo-web (the firmware toolchain) puts cargo in /usr/bin.
clean_path="$wvenv/bin"
for tool in cargo rustc rustup maturin; do
  if env PATH="$clean_path" /bin/sh -c "command -v $tool" >/dev/null; then
    echo "FAIL: $tool is on the clean PATH ($clean_path): the install would not show that no Rust is needed" >&2
    exit 1
  fi
done
env PATH="$clean_path" python -m pip install "${pip_q[@]}" --only-binary :all: "${wheel}[test]"
# The `test` extra brings dask[distributed] (python/examples/fleet_dask.py's test): checked here,
# so a missing one fails with its name rather than inside pytest.
env PATH="$clean_path" python -c "import dask.distributed, sys; print('dask', dask.__version__)" \
  || { echo "FAIL: dask[distributed] is not installed (python/pyproject.toml's test extra)" >&2; exit 1; }

elsewhere="$work/elsewhere"
mkdir -p "$elsewhere"
origin=$(cd "$elsewhere" && env PATH="$clean_path" python -c \
  "import spallgauge, spallgauge._spallgauge as e; print(spallgauge.__file__); print(e.__file__)")
printf '%s\n' "$origin"
case "$origin" in
  "$wvenv"/lib/*/site-packages/spallgauge/*) ;;
  *) echo "FAIL: spallgauge was not imported from $wvenv's site-packages" >&2; exit 1 ;;
esac

echo "-- [$((SECONDS - start)) s] the issue's one-liner from $elsewhere, against the CLI"
py_size=$(cd "$elsewhere" && env PATH="$clean_path" python -c "import spallgauge as sg; t = sg.Table.builtin('NU1007'); print(sg.run_recording(sg.sample_recording(), t, speed_hz=3, load_n=1200)['size_mm'])")
cli_json=$(cargo run --release -q -p firmware-sim -- run --table tables/NU1007.tbl \
  --recording tables/samples/NU1007_outer_0.62mm_1200N_3Hz.wav --speed-hz 3 --load-n 1200 --json)
cli_size=$(printf '%s' "$cli_json" | "$wvenv/bin/python" -c "import json, sys; print(json.load(sys.stdin)['size_mm'])")
echo "python: size_mm $py_size; firmware-sim run: size_mm $cli_size"
[ "$py_size" = "$cli_size" ] || { echo "FAIL: the wheel's size differs from the CLI's" >&2; exit 1; }

echo "-- [$((SECONDS - start)) s] pytest from $elsewhere against the installed package"
pytest_args=(-q -p no:cacheprovider)
if [ ! -d "$root/../shared/recordings" ] && [ "${CI:-}" != true ]; then
  echo "../shared/recordings is absent (and CI is not true): leaving out test_shared_recordings.py and test_fleet_dask.py"
  pytest_args+=(--ignore "$root/python/tests/test_shared_recordings.py"
    --ignore "$root/python/tests/test_fleet_dask.py")
fi
(cd "$elsewhere" && env PATH="$wvenv/bin:$cargo_bin:/usr/bin:/bin" \
  python -m pytest "${pytest_args[@]}" "$root/python/tests")

echo "ok: python step in $((SECONDS - start)) s"
