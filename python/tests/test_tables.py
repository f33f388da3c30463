"""`build_table` gives the bytes `table-gen build` writes and the committed tables hold."""

import pytest

import spallgauge as sg
from conftest import TABLES, cargo_run


def test_build_table_equals_the_committed_nu1007():
    built = sg.build_table("tables/NU1007.toml", threads=2)
    assert isinstance(built, bytes)
    assert built == (TABLES / "NU1007.tbl").read_bytes()
    t = sg.Table.load(built)
    assert t.bearing_name == "NU1007" and t.path is None and len(t) == len(built)


def test_build_table_equals_table_gen_build_and_reports_progress(tmp_path):
    cargo_run("table-gen", "build", "tables/MFPT.toml", "--out-dir", tmp_path, "--quiet")
    calls = []
    built = sg.build_table("tables/MFPT.toml", threads=1, progress=lambda d, n: calls.append((d, n)))
    assert built == (tmp_path / "MFPT.tbl").read_bytes()
    total = calls[-1][1]
    assert calls[-1] == (total, total) and total > 0
    assert all(n == total for _, n in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_a_raising_progress_callback_raises_after_the_build():
    def stop(done, total):
        raise KeyboardInterrupt("stop")

    with pytest.raises(KeyboardInterrupt, match="stop"):
        sg.build_table("tables/MFPT.toml", threads=2, progress=stop)


def test_table_lookups_round_trip():
    t = sg.Table.load("tables/NU1007.tbl")
    assert t.to_bytes() == (TABLES / "NU1007.tbl").read_bytes()
    assert t.kinds == ["outer", "inner"]
    interval = t.interval_s("outer", 1000.0, 4.0, 0.48)
    assert abs(t.size_mm("outer", 1000.0, 4.0, interval) - 0.48) < 1e-3
    f = t.frequencies(4.0)
    assert abs(f["bpfo_hz"] - 27.711) < 1e-3 and abs(f["bpfi_hz"] - 36.289) < 1e-3
    assert t.detection_limit_mm("outer", 1000.0, 4.0) < 0.48
    assert min(t.load_axis_n) <= 1000 <= max(t.load_axis_n)
