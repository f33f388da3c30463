"""`simulate` gives what `table-gen simulate` writes and prints, and the estimator on a
simulated record gives what `firmware-sim run` gives."""

import numpy as np

import spallgauge as sg
from conftest import cargo_json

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
