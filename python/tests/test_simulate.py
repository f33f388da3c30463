"""`simulate` gives what `table-gen simulate` writes and prints, and the estimator on a
simulated record gives what `firmware-sim run` gives."""

import numpy as np
import pytest

import spallgauge as sg
from conftest import cargo_json, cargo_run

SIM = dict(fault="outer", size_mm=0.48, load_n=1000, speed_hz=4, duration_s=3.0,
           fs_hz=20_000, noise_snr_db=10, seed=3)
SIM_ARGS = ["--bearing", "tables/NU1007.toml", "--fault", "outer", "--size-mm", "0.48",
            "--load-n", "1000", "--speed-hz", "4", "--duration-s", "3", "--fs-hz", "20000",
            "--noise-snr-db", "10", "--seed", "3", "--json"]


def test_simulate_equals_the_cli(tmp_path):
    out = tmp_path / "sim.npy"
    cli_info = cargo_json("table-gen", "simulate", *SIM_ARGS, "--out", out)
    t, accel, info = sg.simulate("tables/NU1007.toml", **SIM)
    assert info == cli_info
    cli_accel = np.load(out)
    assert accel.dtype == np.float64 and accel.shape == cli_accel.shape == (60_000,)
    assert np.array_equal(accel, cli_accel)
    assert np.array_equal(t, np.arange(len(accel)) / 20_000.0)
    # The model's interval at 1000 N, 4 Hz (the paper: 0.70 ms; README: 0.73 ms), to the
    # 0.01 ms the README states it with: the model is deterministic, rounding is the margin.
    assert abs(info["interval_s"] - 0.73e-3) <= 0.005e-3


def test_estimator_on_a_simulated_record_equals_the_cli(tmp_path):
    _, accel, _ = sg.simulate("tables/NU1007.toml", **SIM)
    rec = tmp_path / "sim.npy"
    np.save(rec, accel)
    args = ["--table", "tables/NU1007.tbl", "--recording", rec, "--fs-hz", "20000",
            "--speed-hz", "4", "--load-n", "1000", "--json"]
    cli = cargo_json("firmware-sim", "run", *args)
    py = sg.run_recording(str(rec), "tables/NU1007.tbl", fs_hz=20_000, speed_hz=4, load_n=1000)
    assert py == cli
    est = sg.Estimator("tables/NU1007.tbl", fs_hz=20_000, speed_hz=4, load_n=1000)
    est.process(accel.astype(np.float32))
    e = est.estimate()
    assert e.status == cli["status"] == "ok"
    assert e.size_mm == cli["size_mm"]
    # The true size inside the bound, and the size within the worst error the README states
    # on model recordings at 20 kHz (3.1 %, tests/tests/estimator_e2e.rs).
    assert e.size_low_mm <= 0.48 <= e.size_high_mm
    assert abs(e.size_mm - 0.48) <= 0.48 * 0.031


def test_passage_window_by_default():
    t, accel, info = sg.simulate("tables/NU1007.toml")
    assert info["fault"] == "outer" and abs(info["size_mm"] - 0.48) < 1e-12
    assert len(accel) == len(t) > 0
    assert info["passages"] >= 1


SCHEDULE = """
fault = "outer"
fs_hz = 20000
snr_db = 10
seed = 4
tile_s = 1
[[stretch]]
duration_s = 2
size_mm = 0.62
load_n = 1200
speed_hz = 3
[[stretch]]
duration_s = 2
size_mm = 0.62
load_n = 300
speed_hz = 3
gain = 0.5
"""


def test_simulate_schedule_equals_the_cli(tmp_path):
    sched = tmp_path / "step.toml"
    sched.write_text(SCHEDULE)
    out = tmp_path / "step.npy"
    cargo_run("table-gen", "simulate", "--schedule", sched, "--out", out)
    t, accel, truth = sg.simulate_schedule("tables/NU1007.toml", sched)
    assert accel.dtype == np.float64 and accel.shape == (80_000,)
    assert np.array_equal(accel, np.load(out))
    assert np.array_equal(t, np.arange(80_000) / 20_000.0)
    # The truth, as the CLI's .truth.csv gives it.
    lines = (tmp_path / "step.truth.csv").read_text().splitlines()
    keys = lines[0].split(",")
    assert keys == ["start_s", "end_s", "size_mm", "load_n", "speed_hz", "gain"]
    assert truth == [dict(zip(keys, map(float, l.split(",")))) for l in lines[1:]]
    assert truth[1]["load_n"] == 300 and truth[1]["gain"] == 0.5
    # The TOML text itself renders the same.
    _, same, same_truth = sg.simulate_schedule("tables/NU1007.toml", SCHEDULE)
    assert np.array_equal(same, accel) and same_truth == truth


def test_a_bad_schedule_names_the_file_and_the_field(tmp_path):
    sched = tmp_path / "typo.toml"
    sched.write_text(SCHEDULE.replace("load_n = 300", "lod_n = 300"))
    with pytest.raises(sg.ModelError) as e:
        sg.simulate_schedule("tables/NU1007.toml", sched)
    assert str(sched) in str(e.value) and "unknown field `lod_n`" in str(e.value)
