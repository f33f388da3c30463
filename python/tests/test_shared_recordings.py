"""A MATLAB struct field of the shared MFPT recordings (`bearing.gs`, speed and load from the
file) through `run_recording` gives `firmware-sim run --json`'s report."""

import spallgauge as sg
from conftest import ROOT, cargo_json

MFPT = ROOT.parent / "shared" / "recordings" / "mfpt" / "InnerRaceFault_vload_2.mat"


def test_mat_struct_field_equals_the_cli():
    assert MFPT.is_file(), f"{MFPT} is missing: the shared recordings belong beside the checkout"
    cli = cargo_json("firmware-sim", "run", "--table", "tables/MFPT.tbl", "--recording", MFPT,
                     "--signal", "bearing.gs", "--json")
    py = sg.run_recording(str(MFPT), sg.Table.load("tables/MFPT.tbl"), signal="bearing.gs")
    assert py == cli
    assert py["signal"] == "bearing.gs" and py["fault_kind"] == "inner"
    x, fs_hz, info = sg.read_recording(str(MFPT), signal="bearing.gs")
    assert fs_hz == cli["fs_hz"] and len(x) == cli["samples"]
    assert info["shaft_hz"] == cli["shaft_hz"] and info["format"] == "mat"
