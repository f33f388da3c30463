"""A fleet's recordings sized on a Dask cluster: `spallgauge.run_recording` mapped over a
manifest, one task per recording, written as the CSV `firmware-sim batch --out results.csv`
writes (the same columns, rows in manifest order).

    python python/examples/fleet_dask.py ../shared/recordings/manifest.csv --out results.csv
    python python/examples/fleet_dask.py manifest.csv --scheduler tcp://10.0.0.5:8786 --out r.csv

Without --scheduler it starts a `LocalCluster` of --workers threads in this process
(`processes=False`: `run_recording` releases the GIL, so threads run in parallel, and nothing
is pickled). With --scheduler it connects to a running cluster (`dask scheduler` and
`dask worker ADDRESS` on the machines): every worker needs `pip install spallgauge`, and the
manifest's recordings and the tables at the same paths (a shared file system), since a task
reads its file where it runs.

On one machine `firmware-sim batch --threads N` does the same job on every core with no
cluster to run (README.md, "A fleet"); Dask is for more recordings than one machine sizes in
the time there is.

The manifest is `firmware-sim batch`'s (README.md, "`batch` on your own recordings"): a CSV
with a header, only `path` required. A row's table is its `table` cell (a `.tbl` path
relative to the manifest, or a name in --tables), else --table, else the one its bearing and
data set name among the shared recordings' tables, as `batch` chooses it.
"""

import argparse
import csv
import functools
import hashlib
import math
import os
import sys

import numpy as np

import spallgauge as sg

# The CSV's columns, as `firmware-sim batch --out x.csv` writes them.
COLUMNS = (
    "file,dataset,table,true_kind,decided_kind,kind_correct,status,size_mm,size_low_mm,"
    "size_high_mm,true_size_mm,size_error_pct,naive_size_mm,naive_error_pct,why,interval_s,"
    "interval_samples,band_low_hz,band_high_hz,pulses,unpaired_pulses,band_cycles,"
    "capture_cell_samples,snr_bpfo_db,snr_bpfi_db,load_n,load_source,size_at_min_load_mm,"
    "size_at_max_load_mm,fs_hz,error"
).split(",")


def table_for_bearing(bearing, dataset):
    """The shared recordings' table file for a bearing and data set (firmware-sim's
    `batch::table_for_bearing`: HIT-SM first, its bearing is a 6205 too)."""
    b, d = bearing.upper(), dataset.upper()
    if d == "HIT-SM" or "HIT-SM" in b:
        return "HIT-SM.tbl"
    for key, file in (("6205", "6205.tbl"), ("6203", "6203.tbl"), ("NU1007", "NU1007.tbl")):
        if key in b:
            return file
    if d == "MFPT" or "NICE" in b:
        return "MFPT.tbl"
    return None


def resolve_table(value, base, tables):
    """A table value: a path (it has a slash or ends in .tbl; relative ones under `base`) or
    a name in `tables`."""
    if "/" in value or "\\" in value or value.lower().endswith(".tbl"):
        path = os.path.join(base, value)
    else:
        path = os.path.join(tables, value + ".tbl")
    if not os.path.isfile(path):
        raise SystemExit(f"fleet_dask: no table file {path} (value {value!r})")
    return path


def number(text, positive=False):
    """A manifest number: None where empty (or, for the truth columns, not a number)."""
    try:
        v = float(text)
    except ValueError:
        if positive and text:
            raise SystemExit(f"fleet_dask: {text!r} is not a number")
        return None
    if not math.isfinite(v) or (positive and v <= 0):
        if positive:
            raise SystemExit(f"fleet_dask: {text!r} is not a finite number above zero")
        return None
    return v


def read_manifest(path, table_opt, tables):
    """The manifest's rows as dicts: the cells (lower-case names, trimmed), the file's full
    path and the table (its label as `batch` names it, and its path)."""
    root = os.path.dirname(path)
    with open(path, newline="", encoding="utf-8-sig") as f:
        lines = [line for line in f.read().splitlines() if line.strip()]
    reader = csv.reader(lines)
    names = [n.strip().lower() for n in next(reader)]
    if "path" not in names:
        raise SystemExit(f"fleet_dask: {path} has no column 'path'")
    rows = []
    for cells in reader:
        r = {n: c.strip() for n, c in zip(names, cells)}
        r["full_path"] = os.path.join(root, r["path"])
        get = r.get
        if get("table"):
            label, file = r["table"], resolve_table(r["table"], root, tables)
        elif table_opt:
            label, file = table_opt, resolve_table(table_opt, "", tables)
        else:
            label = table_for_bearing(get("bearing", ""), get("dataset", ""))
            if label is None:
                raise SystemExit(f"fleet_dask: {r['path']}: no table (give a table column or --table)")
            file = os.path.join(tables, label)
        r["table_label"], r["table_file"] = label, file
        rows.append(r)
    return rows


@functools.lru_cache(maxsize=None)
def table(path):
    """Each table read once per worker."""
    return sg.Table.load(path)


def size_row(r, block=512):
    """One manifest row through `run_recording`, as `firmware-sim batch` runs it: the row's
    rate, signal, speed (nominal, refined from the signal, where the file records none) and
    load where given; its sha256 checked first where given. Returns (row dict, report or
    None, error or None)."""
    file = r["full_path"]
    want = r.get("sha256", "").lower()
    if want:
        try:
            with open(file, "rb") as f:
                got = hashlib.sha256(f.read()).hexdigest()
        except OSError as e:
            return r, None, f"cannot read {file}: {e}"
        if got != want:
            return r, None, (f"{file}: sha256 {got}, the manifest's sha256 is {want}: "
                             "not the file it describes")
    fs_hz = number(r.get("fs_hz", ""), positive=True)
    rpm, hz = number(r.get("shaft_rpm", ""), True), number(r.get("speed_hz", ""), True)
    speed_hz = rpm / 60.0 if rpm is not None else hz
    signal = r.get("signal_variable") or None
    try:
        # The speed is refined where the file states none (HIT-SM's rpm is from its names).
        _, _, info = sg.read_recording(file, signal=signal, fs_hz=fs_hz)
        report = sg.run_recording(
            file, table(r["table_file"]), signal=signal, fs_hz=fs_hz, speed_hz=speed_hz,
            load_n=number(r.get("radial_load_n", "")),
            refine_speed=info.get("shaft_hz") is None, block=block)
    except sg.Error as e:
        return r, None, str(e)
    return r, report, None


def fmt(v):
    """A number as Rust's `{}` prints an f64 (shortest round trip, never an exponent); an
    empty cell for None."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    return np.format_float_positional(v, unique=True, trim="-")


def quote(s):
    """A text cell as `batch` quotes it."""
    return '"' + s.replace('"', '""') + '"' if any(c in s for c in ',"\n') else s


def kind_of(text):
    """The manifest's fault as `batch` names it: outer, inner, none, or the text."""
    return text.lower() if text.lower() in ("outer", "inner", "none") else text


def pct(v, truth):
    return 100.0 * (v - truth) / truth if v is not None and truth is not None and truth > 0 else None


def csv_line(r, report, error):
    """The row as `firmware-sim batch` writes it."""
    truth = number(r.get("size_mm", ""))
    true_kind = kind_of(r.get("fault", "")) or None
    fs_hz = number(r.get("fs_hz", ""), True)
    c = dict.fromkeys(COLUMNS)
    c.update(file=quote(r["path"]), dataset=quote(r.get("dataset", "")),
             table=quote(r["table_label"]), true_kind=quote(true_kind or ""),
             true_size_mm=fmt(truth))
    if report is None:
        c.update(decided_kind="error", status="error", why=quote(f"could not run: {error}"),
                 error=quote(error), fs_hz=fmt(fs_hz))
    else:
        ok = report["status"] == "ok"
        band = report["band_hz"] or [None, None]
        ends = report["size_at_load_range_mm"] or [None, None]
        decided = report["fault_kind"]
        c.update(
            decided_kind=quote(decided),
            kind_correct=fmt(None if true_kind is None else decided == true_kind),
            status=quote(report["status"]),
            size_error_pct=fmt(pct(report["size_mm"], truth) if ok else None),
            naive_error_pct=fmt(pct(report["naive_size_mm"], truth)),
            why=quote(report["why"] or ""),
            band_low_hz=fmt(band[0]), band_high_hz=fmt(band[1]),
            load_source=quote(report["load_source"]),
            size_at_min_load_mm=fmt(ends[0]), size_at_max_load_mm=fmt(ends[1]),
            fs_hz=fmt(fs_hz if fs_hz is not None else report["fs_hz"]), error="")
        for k in ("size_mm", "size_low_mm", "size_high_mm", "naive_size_mm", "interval_s",
                  "interval_samples", "pulses", "unpaired_pulses", "band_cycles",
                  "capture_cell_samples", "snr_bpfo_db", "snr_bpfi_db", "load_n"):
            c[k] = fmt(report[k])
    return ",".join("" if c[k] is None else c[k] for k in COLUMNS)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("manifest", help="the manifest (CSV), as firmware-sim batch reads it")
    p.add_argument("--out", default="results.csv", help="the results CSV (default results.csv)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler (tcp://host:8786); default: a LocalCluster")
    p.add_argument("--workers", type=int, default=2,
                   help="LocalCluster worker threads (default 2; processes=False)")
    p.add_argument("--table", metavar="PATH|NAME", help="the table of rows without a table cell")
    p.add_argument("--tables", default="tables", metavar="DIR",
                   help="the folder table names are looked up in (default tables)")
    a = p.parse_args(argv)

    from dask.distributed import Client, LocalCluster

    rows = read_manifest(a.manifest, a.table, a.tables)
    if a.scheduler:
        client, cluster = Client(a.scheduler), None
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=False,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = client.map(size_row, rows, pure=False)
        done = client.gather(futures)  # in the order of `rows`: the manifest's
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    with open(a.out, "w", newline="") as f:
        f.write(",".join(COLUMNS) + "\n")
        for r, report, error in done:
            f.write(csv_line(r, report, error) + "\n")
    failed = sum(1 for _, report, _ in done if report is None)
    print(f"{len(done)} rows, {failed} could not run; results written to {a.out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
