"""`run_recording` and `Estimator` on the shipped sample give what `firmware-sim run --json`
gives, to the last digit."""

import numpy as np

import spallgauge as sg
from conftest import SAMPLE, cargo_json

CLI_ARGS = ["--table", "tables/NU1007.tbl", "--recording", SAMPLE, "--speed-hz", "3",
            "--load-n", "1200", "--json"]


def cli_report():
    return cargo_json("firmware-sim", "run", *CLI_ARGS)


def test_run_recording_equals_the_cli_report():
    cli = cli_report()
    table = sg.Table.load("tables/NU1007.tbl")
    py = sg.run_recording(SAMPLE, table, speed_hz=3, load_n=1200)
    assert py == cli
    assert py["status"] == "ok" and py["fault_kind"] == "outer"
    # The sample is a 0.62 mm outer fault: inside the bound; and the README's figures for
    # this run (size 0.617 mm, bound 0.578-0.656 mm) to the 1 µm they are stated with.
    assert py["size_low_mm"] <= 0.62 <= py["size_high_mm"]
    for got, readme in [(py["size_mm"], 0.617), (py["size_low_mm"], 0.578),
                        (py["size_high_mm"], 0.656)]:
        assert abs(got - readme) <= 0.0005, (got, readme)


def test_run_recording_takes_a_table_file_name():
    assert sg.run_recording(SAMPLE, "tables/NU1007.tbl", speed_hz=3, load_n=1200) == cli_report()


def test_estimator_size_equals_the_cli_size_whatever_the_blocks():
    cli = cli_report()
    x, fs_hz, info = sg.read_recording(SAMPLE)
    assert x.dtype == np.float32 and x.shape == (200_000,) and fs_hz == 20_000.0
    assert info["format"] == "wav" and info["signal"] == "0"
    table = sg.Table.load("tables/NU1007.tbl")
    for block in (512, 1000, 4096, len(x)):
        est = sg.Estimator(table, fs_hz=fs_hz, speed_hz=3.0, load_n=1200)
        for i in range(0, len(x), block):
            est.process(x[i:i + block])
        e = est.estimate()
        assert isinstance(e, sg.Estimate)
        assert e.status == cli["status"] == "ok"
        assert e.kind == "outer"
        assert e.size_mm == cli["size_mm"], block
        assert e.size_low_mm == cli["size_low_mm"] and e.size_high_mm == cli["size_high_mm"]
        assert e.interval_s == cli["interval_s"]
        assert e.interval_spread_s == cli["interval_spread_s"]
        assert e.pulses_used == cli["pulses_used"] and e.pulses == cli["pulses"]
        assert e.samples == cli["samples"] == len(x)
        assert list(e.band_hz) == cli["band_hz"]
        assert e.snr_bpfo_db == cli["snr_bpfo_db"]
        assert e.to_dict()["size_mm"] == e.size_mm
    assert est.ram_bytes == cli["estimator_ram_bytes"]


def test_estimator_reads_the_array_in_place_and_accepts_a_view():
    x, fs_hz, _ = sg.read_recording(SAMPLE)
    est = sg.Estimator("tables/NU1007.tbl", fs_hz=fs_hz, speed_hz=3.0, load_n=1200)
    est.process(x[:0])  # an empty block is fine
    est.process(x[:1000])
    assert est.estimate().samples == 1000
    assert est.estimate().status == "measuring"


def test_load_range_gives_the_size_at_both_ends():
    x, fs_hz, _ = sg.read_recording(SAMPLE)
    est = sg.Estimator("tables/NU1007.tbl", fs_hz=fs_hz, speed_hz=3.0, load_n=1200,
                       load_range_n=(1000, 1400))
    est.process(x)
    e = est.estimate()
    lo, hi = e.size_range_mm
    assert e.status == "ok" and lo != hi
    assert e.size_low_mm <= min(lo, hi) and e.size_high_mm >= max(lo, hi)


def test_a_rate_that_contradicts_the_file_raises_unless_overridden():
    table = sg.Table.load("tables/NU1007.tbl")
    try:
        sg.run_recording(SAMPLE, table, fs_hz=48_000, speed_hz=3, load_n=1200)
    except sg.RecordingError as e:
        assert "48000 Hz" in str(e) and "header says 20000 Hz" in str(e), str(e)
    else:
        raise AssertionError("fs_hz=48000 on a 20 kHz WAV did not raise")
    py = sg.run_recording(SAMPLE, table, fs_hz=48_000, fs_hz_override=True, speed_hz=3,
                          load_n=1200)
    cli = cargo_json("firmware-sim", "run", *CLI_ARGS, "--fs-hz", "48000", "--fs-hz-override",
                     codes=(0, 1))
    assert py == cli
    assert (py["fs_hz"], py["fs_source"], py["file_fs_hz"]) == \
        (48000.0, "given, overriding the file's", 20000.0)
