#!/usr/bin/env python3
"""Fetch the public real-rig recordings the tests read, as ../shared/recordings lays them out.

    python3 scripts/fetch-recordings.py OUT [--sources recordings/sources.csv] [--base BASE]

`recordings/sources.csv` gives, for every file of `recordings/manifest.csv`, its public
repository, the pinned commit, its path there and its sha256. This script downloads each file
from its repository at that commit into OUT/<path>, checks its sha256 (a file whose hash
differs is refused: removed, named in the message, exit 1), and copies the list's
manifest.csv and README.md beside them, so that OUT is what the tests expect of
../shared/recordings: point them at it with SPALLGAUGE_RECORDINGS=OUT.

A file already in OUT with the listed sha256 is kept (a restored cache is verified, not
downloaded again); one with another hash is fetched again.

BASE (--base, or the environment variable SPALLGAUGE_RECORDINGS_BASE) replaces the web: a
local directory laid out as <BASE>/<repo>/<commit>/<source path> (a mirror; how the fetch is
tested on a machine without the internet), or an http(s) URL prefix of the same layout. Only
the address of a file differs: a local base is read through a file:// URL by the same
urlopen, hashing and checking code as the web.

Needs only Python 3 (3.8 or later) and its standard library. Exit status: 0 every file is
in OUT with its sha256; 1 a file could not be fetched or was refused; 2 usage or a list that
cannot be read.
"""

import argparse
import csv
import hashlib
import os
import re
import shutil
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path, PurePosixPath

# Raw file contents of a public repository at a commit (the only host this script uses).
WEB_TEMPLATE = "https://raw.githubusercontent.com/{repo}/{commit}/{path}"
BASE_ENV = "SPALLGAUGE_RECORDINGS_BASE"
COLUMNS = ("path", "source_repo", "source_commit", "source_path", "sha256")
# Network errors are retried this many times in all (a missing file is not).
ATTEMPTS = 3
TIMEOUT_S = 60
CHUNK = 1 << 20


class ListError(Exception):
    """sources.csv or manifest.csv cannot be used."""


def read_sources(sources):
    """The rows of sources.csv, checked: its columns, a relative path without `..`, a
    repository owner/name, a 40-hex commit, a 64-hex sha256, every path once."""
    try:
        with open(sources, newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                raise ListError(f"{sources}: no column {', '.join(missing)}")
            rows = list(reader)
    except OSError as e:
        raise ListError(f"cannot read {sources}: {e}") from e
    seen = set()
    for line, row in enumerate(rows, start=2):
        where = f"{sources} line {line}"
        p = PurePosixPath(row["path"])
        if not row["path"] or p.is_absolute() or ".." in p.parts:
            raise ListError(f"{where}: path {row['path']!r} is not a relative path inside OUT")
        if row["path"] in seen:
            raise ListError(f"{where}: path {row['path']} is listed twice")
        seen.add(row["path"])
        if not re.fullmatch(r"[A-Za-z0-9_.-]+/[A-Za-z0-9_.-]+", row["source_repo"]):
            raise ListError(f"{where}: source_repo {row['source_repo']!r} is not owner/name")
        if not re.fullmatch(r"[0-9a-f]{40}", row["source_commit"]):
            raise ListError(f"{where}: source_commit {row['source_commit']!r} is not a commit")
        sp = PurePosixPath(row["source_path"])
        if not row["source_path"] or sp.is_absolute() or ".." in sp.parts:
            raise ListError(f"{where}: source_path {row['source_path']!r} is not a relative path")
        if not re.fullmatch(r"[0-9a-f]{64}", row["sha256"]):
            raise ListError(f"{where}: sha256 {row['sha256']!r} is not 64 hex digits")
    if not rows:
        raise ListError(f"{sources}: no files listed")
    return rows


def check_manifest(manifest, rows):
    """manifest.csv lists the same files with the same sha256 as sources.csv."""
    try:
        with open(manifest, newline="", encoding="utf-8") as f:
            m = {r["path"]: r["sha256"] for r in csv.DictReader(f)}
    except (OSError, KeyError) as e:
        raise ListError(f"cannot read path and sha256 from {manifest}: {e}") from e
    s = {r["path"]: r["sha256"] for r in rows}
    if m != s:
        only_m = sorted(set(m) - set(s))
        only_s = sorted(set(s) - set(m))
        differ = sorted(p for p in set(m) & set(s) if m[p] != s[p])
        raise ListError(
            f"{manifest} and the sources list disagree: only in the manifest {only_m}, "
            f"only in the sources {only_s}, different sha256 {differ}"
        )


def address(base, row):
    """The URL of a row's file: on the web, under an http(s) base, or in a local mirror
    (a file:// URL). The one place the three differ."""
    parts = (row["source_repo"], row["source_commit"], row["source_path"])
    if base is None:
        repo, commit, path = parts
        return WEB_TEMPLATE.format(repo=repo, commit=commit, path=urllib.parse.quote(path))
    if re.match(r"https?://", base):
        return base.rstrip("/") + "/" + "/".join(urllib.parse.quote(p) for p in parts)
    return Path(base, *parts).resolve().as_uri()


def sha256_of(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(CHUNK), b""):
            h.update(block)
    return h.hexdigest()


def permanent(e):
    """Whether a failed read would fail again: an HTTP status below 500, or a file that is
    not there (or not readable) in a local base."""
    if isinstance(e, urllib.error.HTTPError):
        return e.code < 500
    reason = e.reason if isinstance(e, urllib.error.URLError) else e
    return isinstance(reason, (FileNotFoundError, IsADirectoryError, PermissionError))


def download(url, part):
    """Copy `url` into the file `part`; return (sha256, first bytes). Retries network
    errors, not a missing file."""
    for attempt in range(1, ATTEMPTS + 1):
        try:
            h = hashlib.sha256()
            head = b""
            with urllib.request.urlopen(url, timeout=TIMEOUT_S) as r, open(part, "wb") as out:
                for block in iter(lambda: r.read(CHUNK), b""):
                    if len(head) < 64:
                        head += block[: 64 - len(head)]
                    h.update(block)
                    out.write(block)
            return h.hexdigest(), head
        except OSError as e:  # URLError, HTTPError, timeouts and resets are OSErrors
            if attempt == ATTEMPTS or permanent(e):
                raise
        print(f"  retrying {url} (attempt {attempt + 1} of {ATTEMPTS})", file=sys.stderr)
        time.sleep(2 * attempt)
    raise AssertionError("unreachable")


def fetch(row, out, base):
    """Put one row's file into OUT with its sha256; return an error message or None."""
    dest = out / row["path"]
    want = row["sha256"]
    if dest.is_file():
        got = sha256_of(dest)
        if got == want:
            print(f"kept     {row['path']} (sha256 as listed)")
            return None
        print(f"replacing {row['path']}: its sha256 {got} is not the listed {want}")
        dest.unlink()
    url = address(base, row)
    dest.parent.mkdir(parents=True, exist_ok=True)
    part = dest.with_name(dest.name + ".part")
    try:
        got, head = download(url, part)
    except OSError as e:
        part.unlink(missing_ok=True)
        return f"{row['path']}: cannot fetch {url}: {e}"
    if got != want:
        part.unlink()
        hint = ""
        if head.startswith(b"version https://git-lfs"):
            hint = " (the repository serves a Git LFS pointer, not the file)"
        return (
            f"{row['path']}: refused, its sha256 is {got} but the sources list says {want}"
            f" (from {url}){hint}"
        )
    os.replace(part, dest)
    print(f"fetched  {row['path']}")
    return None


def main(argv):
    here = Path(__file__).resolve().parent.parent
    ap = argparse.ArgumentParser(
        description="Fetch the recordings of recordings/sources.csv into OUT, sha256 checked."
    )
    ap.add_argument("out", type=Path, help="folder to fill (created); then SPALLGAUGE_RECORDINGS=OUT")
    ap.add_argument(
        "--sources",
        type=Path,
        default=here / "recordings" / "sources.csv",
        help="the list (default: recordings/sources.csv); manifest.csv and README.md beside it are copied to OUT",
    )
    ap.add_argument(
        "--base",
        default=os.environ.get(BASE_ENV) or None,
        help=f"instead of the web: a local mirror <BASE>/<repo>/<commit>/<source path>, or an "
        f"http(s) URL prefix of that layout (default: ${BASE_ENV}, else the web)",
    )
    args = ap.parse_args(argv)
    try:
        rows = read_sources(args.sources)
        manifest = args.sources.with_name("manifest.csv")
        check_manifest(manifest, rows)
    except ListError as e:
        print(f"FAIL: {e}", file=sys.stderr)
        return 2
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    where = "the web" if args.base is None else args.base
    print(f"fetching {len(rows)} files of {args.sources} from {where} into {out}")
    errors = [e for e in (fetch(r, out, args.base) for r in rows) if e]
    for name in ("manifest.csv", "README.md"):
        src = args.sources.with_name(name)
        if src.is_file():
            shutil.copyfile(src, out / name)
    if errors:
        for e in errors:
            print(f"FAIL: {e}", file=sys.stderr)
        print(f"FAIL: {len(errors)} of {len(rows)} files not in {out}", file=sys.stderr)
        return 1
    print(f"ok: {len(rows)} files in {out}, each with its listed sha256")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
