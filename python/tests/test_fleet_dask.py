"""python/examples/fleet_dask.py on a two-worker LocalCluster over the shared recordings
writes, row by row, the CSV `firmware-sim batch --out results.csv` writes."""
import csv
import subprocess
import sys

from conftest import ROOT, cargo_run

MANIFEST = ROOT.parent / "shared" / "recordings" / "manifest.csv"
SCRIPT = ROOT / "python" / "examples" / "fleet_dask.py"


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def test_fleet_dask_writes_the_rows_of_firmware_sim_batch(tmp_path):
    assert MANIFEST.is_file(), f"{MANIFEST} is missing: the shared recordings belong beside the checkout"
    import dask.distributed  # noqa: F401  (the `test` extra installs dask[distributed])

    ours = tmp_path / "dask.csv"
    p = subprocess.run([sys.executable, str(SCRIPT), str(MANIFEST), "--out", str(ours),
                        "--workers", "2", "--tables", str(ROOT / "tables")],
                       cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "45 rows, 0 could not run" in p.stdout, p.stdout

    theirs = tmp_path / "batch.csv"
    cargo_run("firmware-sim", "batch", MANIFEST, "--out", theirs, "--quiet")
    with open(ours, newline="") as f:
        a = list(csv.reader(f))
    with open(theirs, newline="") as f:
        b = list(csv.reader(f))
    assert a[0] == b[0], "the header differs"
    assert len(a) == len(b) == 46
    for line, (x, y) in enumerate(zip(a[1:], b[1:]), start=2):
        assert len(x) == len(y) == len(b[0]), f"line {line}"
        for name, p, q in zip(b[0], x, y):
            # A number is the same f64 (Rust and Python print a tie of two shortest digit
            # strings differently: 9.236709594726562 / ...563 are one double).
            same = p == q or (number(p) is not None and number(p) == number(q))
            assert same, f"line {line} ({x[0]}), column {name}: {p!r}, firmware-sim batch {q!r}"
    # The rows are sized as `batch` sizes them: HIT-SM's 16 `ok` and MFPT's inner fault at
    # vload 3 (1.10 mm; its size is not documented).
    status, dataset = b[0].index("status"), b[0].index("dataset")
    oks = [row[dataset] for row in a[1:] if row[status] == "ok"]
    assert (oks.count("HIT-SM"), oks.count("MFPT"), len(oks)) == (16, 1, 17), oks
