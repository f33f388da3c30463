"""NumPy conventions: samples as any real 1-D array-like (float64, float32, integer ADC codes
with a scale, any strides), converted once; lookups that broadcast; axes as arrays; one rule
for bad arrays (`ArrayError`, a `ValueError`)."""

import numpy as np
import pytest

import spallgauge as sg
from conftest import SAMPLE, cargo_json

TABLE = "tables/NU1007.tbl"


def sample():
    x, fs_hz, _ = sg.read_recording(SAMPLE)
    return x, fs_hz


def quantised():
    """The sample as int16 ADC codes and the volts per code (a power of two, so that
    codes * scale is exact in float32 and float64 alike: the same signal in every dtype)."""
    x, fs_hz = sample()
    scale = float(2.0 ** np.ceil(np.log2(float(np.abs(x).max()) / 32000)))
    codes = np.round(x / scale).astype(np.int16)
    return codes, scale, fs_hz


def estimate(samples, fs_hz, **kw):
    est = sg.Estimator(TABLE, fs_hz=fs_hz, speed_hz=3.0, load_n=1200)
    est.process(samples, **kw)
    return est.estimate()


def reference():
    codes, scale, fs_hz = quantised()
    return estimate((codes * scale).astype(np.float32), fs_hz)


def same(a, b):
    assert a.to_dict() == b.to_dict()


def test_float32_samples_give_the_sizes():
    e = reference()
    assert e.status == "ok" and e.kind == "outer"
    assert abs(e.size_mm - 0.617) < 0.005  # the quantised sample, beside the WAV's 0.617 mm


def test_float64_samples_give_the_float32_estimate():
    codes, scale, fs_hz = quantised()
    x64 = codes * scale
    assert x64.dtype == np.float64
    same(estimate(x64, fs_hz), reference())
    # Values that float32 does not hold: rounded once to nearest, as astype(np.float32).
    x, fs_hz = sample()
    y = x.astype(np.float64) * (1 + 1e-9)
    same(estimate(y, fs_hz), estimate(y.astype(np.float32), fs_hz))


def test_int16_codes_with_a_scale_give_the_float32_estimate():
    codes, scale, fs_hz = quantised()
    assert codes.dtype == np.int16
    same(estimate(codes, fs_hz, scale=scale), reference())


def test_int32_codes_and_lists_with_a_scale():
    codes, scale, fs_hz = quantised()
    same(estimate(codes.astype(np.int32), fs_hz, scale=scale), reference())
    # A Python list (int64 through float64).
    same(estimate(codes[:50_000].tolist(), fs_hz, scale=scale),
         estimate((codes[:50_000] * scale).astype(np.float32), fs_hz))


def test_scale_multiplies_float_samples_too():
    x, fs_hz = sample()
    same(estimate(x * 0.5, fs_hz, scale=2.0), estimate(x, fs_hz))


def test_a_strided_view_is_read_as_its_elements():
    x, fs_hz = sample()
    both = np.empty(2 * len(x), dtype=np.float32)
    both[0::2], both[1::2] = x, -1.0
    view = both[0::2]
    assert not view.flags.c_contiguous
    same(estimate(view, fs_hz), estimate(x, fs_hz))
    # Reversed twice, and a column of a 2-D array.
    same(estimate(x[::-1][::-1], fs_hz), estimate(x, fs_hz))
    same(estimate(np.stack([x, x], axis=1)[:, 1], fs_hz), estimate(x, fs_hz))
    # Big-endian float64 (what a MATLAB export may give).
    same(estimate(x.astype(">f8"), fs_hz), estimate(x, fs_hz))


@pytest.mark.parametrize("bad", [
    np.zeros((10, 10), dtype=np.float32), np.zeros(10, dtype=np.complex64),
    np.array([1.0, None], dtype=object), np.array(["a", "b"]), np.zeros(10, dtype=bool),
    np.float32(1.0), [[1.0, 2.0], [3.0]],
], ids=["2-D", "complex", "object", "str", "bool", "0-D", "ragged"])
def test_bad_arrays_raise_array_error(bad):
    est = sg.Estimator(TABLE, fs_hz=20_000, speed_hz=3, load_n=1200)
    with pytest.raises(sg.ArrayError) as e:
        est.process(bad)
    assert isinstance(e.value, ValueError) and isinstance(e.value, sg.ConfigError)
    with pytest.raises(sg.ArrayError):
        sg.run_recording((bad, 20_000.0), TABLE, speed_hz=3, load_n=1200)
    assert est.estimate().samples == 0


def test_bad_scale_and_empty_arrays():
    est = sg.Estimator(TABLE, fs_hz=20_000, speed_hz=3, load_n=1200)
    for s in (0.0, float("nan"), float("inf")):
        with pytest.raises(sg.ConfigError, match="scale"):
            est.process(np.zeros(10, dtype=np.int16), scale=s)
    est.process(np.zeros(0))  # an empty block is fine for a stream
    with pytest.raises(sg.ArrayError, match="no samples"):
        sg.run_recording((np.zeros(0), 20_000.0), TABLE, speed_hz=3, load_n=1200)


def test_run_recording_takes_samples_in_memory():
    cli = cargo_json("firmware-sim", "run", "--table", TABLE, "--recording", SAMPLE,
                     "--speed-hz", "3", "--load-n", "1200", "--json")
    x, fs_hz = sample()
    for rec, kw in [((x, fs_hz), {}), ((x.astype(np.float64), fs_hz), {}), (x, dict(fs_hz=fs_hz))]:
        py = sg.run_recording(rec, TABLE, speed_hz=3, load_n=1200, **kw)
        assert py["recording"] == "<array>"
        # The fields that name the input: the file's header gave its rate, the array's is given.
        assert (py["fs_source"], py["file_fs_hz"]) == ("given", None)
        naming = ("recording", "signal", "fs_source", "file_fs_hz")
        assert {k: v for k, v in py.items() if k not in naming} == \
            {k: v for k, v in cli.items() if k not in naming}
    codes, scale, fs_hz = quantised()
    a = sg.run_recording((codes, fs_hz), TABLE, speed_hz=3, load_n=1200, scale=scale)
    b = sg.run_recording(((codes * scale).astype(np.float32), fs_hz), TABLE, speed_hz=3,
                         load_n=1200)
    assert a == b


def test_run_recording_on_an_array_needs_its_rate_and_speed():
    x, fs_hz = sample()
    with pytest.raises(sg.ConfigError, match="sampling rate"):
        sg.run_recording(x, TABLE, speed_hz=3)
    with pytest.raises(sg.ConfigError, match="once"):
        sg.run_recording((x, fs_hz), TABLE, fs_hz=fs_hz, speed_hz=3)
    with pytest.raises(sg.ConfigError, match="speed"):
        sg.run_recording((x, fs_hz), TABLE)
    with pytest.raises(sg.ConfigError, match="scale"):
        sg.run_recording(SAMPLE, TABLE, speed_hz=3, scale=2.0)


def test_lookups_broadcast_and_scalars_stay_scalars():
    t = sg.Table.load(TABLE)
    s = t.interval_s("outer", 1000.0, 4.0, 0.48)
    assert type(s) is float
    assert type(t.size_mm("outer", 1000, 4, s)) is float
    loads = np.array([600.0, 1000.0, 1400.0])
    sizes = np.array([[0.4], [0.48]])
    grid = t.interval_s("outer", loads, 4.0, sizes)
    assert isinstance(grid, np.ndarray) and grid.shape == (2, 3) and grid.dtype == np.float64
    for i, size in enumerate(sizes[:, 0]):
        for j, q in enumerate(loads):
            assert grid[i, j] == t.interval_s("outer", q, 4.0, size)
    back = t.size_mm("outer", loads, 4.0, grid)
    assert back.shape == (2, 3)
    assert np.allclose(back, np.broadcast_to(sizes, (2, 3)), atol=1e-3)
    lim = t.detection_limit_mm("outer", loads, [[3.0], [4.0]])
    assert lim.shape == (2, 3) and lim[1, 1] == t.detection_limit_mm("outer", 1000.0, 4.0)
    # Where the table cannot answer: NaN in an array, TableError for scalars.
    out = t.size_mm("outer", [1000.0, 1e9], 4.0, s)
    assert out[0] == pytest.approx(0.48, abs=1e-3) and np.isnan(out[1])
    with pytest.raises(sg.TableError):
        t.size_mm("outer", 1e9, 4.0, s)
    with pytest.raises(sg.ArrayError, match="broadcast"):
        t.size_mm("outer", [1.0, 2.0], [3.0, 4.0, 5.0], s)
    with pytest.raises(sg.ArrayError):
        t.size_mm("outer", 1000.0, 4.0, 1j)


def test_axes_are_arrays():
    t = sg.Table.load(TABLE)
    for axis in (t.load_axis_n, t.speed_axis_hz, t.size_axis_mm):
        assert isinstance(axis, np.ndarray) and axis.dtype == np.float64 and axis.ndim == 1
        assert len(axis) >= 2 and np.all(np.diff(axis) > 0)
