"""Type stubs of spallgauge: the estimator, the recordings harness and the dynamic model on
NumPy arrays. Units as on the command line: fs_hz, speed_hz, load_n, size_mm; results carry
their unit in their names (interval_s, size_mm, band_hz, snr_bpfo_db)."""

import os
from typing import Any, Callable, Literal, Optional, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str
__all__: list[str]

PathLike = Union[str, "os.PathLike[str]"]
# Samples: any real 1-D array-like (float32 read in place if C-contiguous; float64, integer
# ADC codes with scale=, strided views converted once to float32).
Samples = npt.ArrayLike
# A lookup argument: a scalar, or an array-like that broadcasts with the others.
Real = Union[float, int, np.floating[Any], np.integer[Any]]
FloatArray = npt.NDArray[np.float64]
FaultKind = Literal["outer", "inner"]
FaultSelect = Literal["auto", "outer", "inner"]
Status = Literal[
    "measuring", "ok", "no_fault_found", "below_detection_limit", "outside_table",
    "input_problem", "inconsistent", "unpaired", "ambiguous", "capture_too_short", "stale",
    "below_resolution", "band_limited", "weak_entry", "not_configured",
]

class Error(Exception):
    """Base class of every error spallgauge raises."""

class TableError(Error, ValueError):
    """A calibration table that is corrupt or not a table, or cannot answer a lookup."""

class TableFileError(TableError, OSError):
    """A table file that cannot be read (missing, no permission)."""

class ConfigError(Error, ValueError):
    """Settings refused (sample rate, speed, load, fault kind, scale, a NaN)."""

class ArrayError(ConfigError):
    """Samples or lookup arguments that are not a real array of the right shape (2-D,
    complex, object, strings, booleans, or empty where samples are needed)."""

class RecordingError(Error):
    """A recording that lacks its sampling rate or speed, or the signal asked for."""

class RecordingFileError(RecordingError, OSError):
    """A recording file that cannot be opened or read (missing, unreadable, malformed)."""

class ModelError(Error):
    """A bearing definition, simulation or table build that failed."""

def tables() -> list[str]:
    """Bearing names of the tables installed with the package (Table.builtin(name))."""

def sample_recording() -> str:
    """Path of the sample recording installed with the package (NU1007 outer 0.62 mm, 1200 N,
    3 Hz, 20 kHz WAV)."""

class Table:
    """A calibration table (.tbl): the speed-normalised dual-impulse interval over fault
    kind x load x speed x size for one bearing, validated once (magic, version, CRC)."""

    @staticmethod
    def load(source: Union[PathLike, bytes]) -> "Table":
        """Load from a file name or from bytes; raises TableError if invalid (TableFileError,
        an OSError, if the file cannot be read)."""
    @staticmethod
    def builtin(name: str) -> "Table":
        """A table installed with the package, by bearing name (tables() lists them)."""
    def to_bytes(self) -> bytes:
        """The table's bytes, exactly as stored (what `table-gen build` writes)."""
    @property
    def path(self) -> Optional[str]:
        """The file it was read from (None: loaded from bytes)."""
    @property
    def bearing_name(self) -> str: ...
    @property
    def format_version(self) -> int: ...
    @property
    def model_version(self) -> int: ...
    @property
    def crc32(self) -> int: ...
    @property
    def kinds(self) -> list[FaultKind]: ...
    @property
    def load_axis_n(self) -> FloatArray:
        """Load axis, N."""
    @property
    def speed_axis_hz(self) -> FloatArray:
        """Speed axis, Hz."""
    @property
    def size_axis_mm(self) -> FloatArray:
        """Size axis, mm."""
    @property
    def rig_load_n(self) -> Optional[float]:
        """The definition's rig load, N."""
    def frequencies(self, speed_hz: float) -> dict[str, float]:
        """shaft_hz, ftf_hz, bpfo_hz, bpfi_hz, bsf_hz, surface_speed_m_s at speed_hz."""
    @overload
    def interval_s(self, kind: FaultKind, load_n: Real, speed_hz: Real, size_mm: Real) -> float: ...
    @overload
    def interval_s(
        self, kind: FaultKind, load_n: npt.ArrayLike, speed_hz: npt.ArrayLike, size_mm: npt.ArrayLike
    ) -> Union[float, FloatArray]:
        """Dual-impulse interval of a size_mm fault, s (forward lookup). Arguments broadcast:
        scalars give a float (TableError where the table cannot answer), arrays a float64
        array of the broadcast shape (NaN where it cannot)."""
    @overload
    def size_mm(self, kind: FaultKind, load_n: Real, speed_hz: Real, interval_s: Real) -> float: ...
    @overload
    def size_mm(
        self, kind: FaultKind, load_n: npt.ArrayLike, speed_hz: npt.ArrayLike, interval_s: npt.ArrayLike
    ) -> Union[float, FloatArray]:
        """Fault size giving interval_s, mm (the estimator's inverse lookup); broadcasts as
        interval_s."""
    @overload
    def detection_limit_mm(self, kind: FaultKind, load_n: Real, speed_hz: Real) -> float: ...
    @overload
    def detection_limit_mm(
        self, kind: FaultKind, load_n: npt.ArrayLike, speed_hz: npt.ArrayLike
    ) -> Union[float, FloatArray]:
        """Smallest measurable size, mm (inf where the element never unloads); broadcasts."""
    def __len__(self) -> int: ...

class Estimate:
    """What the estimator says now; immutable. A size is given with status "ok"."""

    kind: Optional[FaultKind]
    fault_kind: Literal["outer", "inner", "none", "undecided"]
    status: Status
    input_problem: Optional[Literal["non_finite", "clipping", "silent"]]
    interval_s: Optional[float]
    """Median dual-impulse interval, s."""
    interval_spread_s: Optional[float]
    """1.4826 MAD of the intervals, s."""
    size_mm: Optional[float]
    """Fault size, mm."""
    size_low_mm: Optional[float]
    """Lower size bound, mm."""
    size_high_mm: Optional[float]
    """Upper size bound, mm."""
    size_range_mm: Optional[Tuple[float, float]]
    """With a load range: the size at its low and high end, mm."""
    pulses_used: int
    shaft_hz: float
    """Shaft speed in use, Hz."""
    band_hz: Optional[Tuple[float, float]]
    """Demodulation band, Hz."""
    snr_bpfo_db: Optional[float]
    snr_bpfi_db: Optional[float]
    spectrum_blocks: int
    lookup_error: Optional[str]
    samples: int
    nonfinite_samples: int
    clipped_samples: int
    pulses: int
    unpaired_pulses: int
    evidence_age_s: Optional[float]
    """Seconds of stream since the last pulse that gave an interval (``ok`` needs it below
    32 BPFO periods, else ``stale``)."""
    capture_cell_samples: int
    """Signal samples per captured value: 1 at the full rate, more in a long capture (an
    interval longer than the full-rate capture holds, timed in cells)."""
    def to_dict(self) -> dict[str, Any]: ...

class Estimator:
    """The streaming spall-size estimator, as firmware runs it (Estimator<'_, 1024>)."""

    def __init__(
        self,
        table: Union[Table, PathLike, bytes],
        fs_hz: float,
        speed_hz: float,
        load_n: Optional[float] = None,
        *,
        load_range_n: Optional[Tuple[float, float]] = None,
        refine_speed: bool = False,
        fault: FaultSelect = "auto",
        clip_level: Optional[float] = None,
        silent_s: Optional[float] = 0.5,
    ) -> None:
        """Without load_n the load is unknown (as `firmware-sim run` without --load-n): the
        table's rig load, with bounds over load_range_n, by default the table's load axis."""
    def process(self, samples: Samples, *, scale: Optional[float] = None) -> None:
        """Feed a block: any real 1-D array-like (float32, float64, int16/int32 ADC codes
        times scale), any length and strides. C-contiguous float32 without scale is read in
        place; anything else is converted once to float32. ArrayError for bad arrays."""
    @property
    def load_n(self) -> float:
        """The load in use, N (the table's rig load where unknown)."""
    @property
    def load_range_n(self) -> Optional[Tuple[float, float]]:
        """The load range the bounds cover, N (None: the load is known)."""
    def estimate(self) -> Estimate: ...
    def set_speed_hz(self, speed_hz: float) -> None: ...
    def set_load_n(self, load_n: float) -> None: ...
    @property
    def table(self) -> Table: ...
    @property
    def ram_bytes(self) -> int:
        """The estimator's whole state, bytes."""
    @property
    def max_interval_s(self) -> float:
        """Longest dual-impulse interval the pulse capture holds now, s."""

def run_recording(
    recording: Union[PathLike, Tuple[Samples, float], Samples],
    table: Union[Table, PathLike],
    *,
    signal: Optional[str] = None,
    fs_hz: Optional[float] = None,
    fs_hz_override: bool = False,
    speed_hz: Optional[float] = None,
    speed_rpm: Optional[float] = None,
    load_n: Optional[float] = None,
    load_range_n: Optional[Tuple[float, float]] = None,
    refine_speed: bool = False,
    fault: FaultSelect = "auto",
    block: int = 512,
    clip_level: Optional[float] = None,
    scale: Optional[float] = None,
) -> dict[str, Any]:
    """Replay a recording through the firmware estimator: the dict `firmware-sim run --json`
    prints (sizes in mm, intervals in s). The recording is a file, (samples, fs_hz), or an
    array with fs_hz= (converted once to float32; the report names it "<array>"). An fs_hz
    that contradicts the file's rate raises RecordingError unless fs_hz_override=True. Without
    load_n the load is unknown. Releases the GIL."""

def read_recording(
    recording: PathLike, *, signal: Optional[str] = None, fs_hz: Optional[float] = None
) -> Tuple[npt.NDArray[np.float32], float, dict[str, Any]]:
    """(samples float32, fs_hz, info) with the harness's readers (WAV, CSV, NPY, MAT)."""

def simulate(
    bearing: PathLike,
    *,
    fault: Literal["outer", "inner", "none"] = "outer",
    size_mm: float = 0.48,
    load_n: Optional[float] = None,
    speed_hz: float = 4.0,
    duration_s: Optional[float] = None,
    fs_hz: float = 20_000.0,
    integrator: Literal["dopri5", "rk4"] = "dopri5",
    dt_s: Optional[float] = None,
    fault_depth_mm: Optional[float] = None,
    excitation: Literal["paper", "step", "half_sine"] = "paper",
    amplitude_um: Optional[float] = None,
    impact: bool = False,
    noise_snr_db: Optional[float] = None,
    seed: int = 1,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], dict[str, Any]]:
    """(t_s, accel_m_s2, info): the seat acceleration as `table-gen simulate --out` writes
    it and the summary `--json` prints. Releases the GIL."""

def simulate_schedule(
    bearing: PathLike,
    schedule: Union[PathLike, str],
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], list[dict[str, float]]]:
    """(t_s, accel_m_s2, truth): a schedule (a file, or its TOML text: a str with a line
    break) rendered as `table-gen simulate --schedule --out x.npy` writes it, and the truth,
    one dict per held stretch (start_s, end_s, size_mm, load_n, speed_hz, gain). Releases the
    GIL."""

def build_table(
    bearing: PathLike,
    *,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> bytes:
    """The table bytes `table-gen build` writes for the definition; progress(done, total)
    about every 0.2 s and at the end. Releases the GIL."""
