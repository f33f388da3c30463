#!/usr/bin/env python3
"""Write the hand-made seed inputs of the `table_from_bytes` and `recordings` fuzz targets.

Run from anywhere: `python3 fuzz/make_seeds.py`. Standard library only. The `estimator` seeds
are inputs kept from fuzzing runs (`cargo fuzz cmin`), since its input is `arbitrary`-encoded.

Recording seeds start with the target's selector byte: bits 0-1 format (0 WAV, 1 CSV, 2 NPY,
3 MAT), bits 2-4 signal option, bits 5-6 rate option, bit 7 block reads (then a block-size
byte follows).
"""
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def out(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def signal(n, scale=1.0):
    return [scale * (math.sin(0.3 * i) * math.exp(-(i % 25) / 5.0)) for i in range(n)]


# --- tables: flag byte (bit 0 = repair CRC) + table + query bytes ------------------------
QUERIES = bytes(
    [0x1A, 0x00, 0x80, 0x00, 0x80, 0x00, 0x40, 0x30,
     0x1B, 0xFF, 0xFF, 0x10, 0x00, 0x20, 0x80, 0x34,
     0x10, 0x34, 0x12, 0x78, 0x56, 0xBC, 0x9A, 0x00,
     0x0D, 0x01, 0x00, 0x02, 0x00, 0x03, 0x00, 0x21]
)
for name, flags in [("NU1007", (1,)), ("6205", (1,)), ("6203", (1,)), ("MFPT", (0, 1))]:
    tbl = open(os.path.join(ROOT, "tables", name + ".tbl"), "rb").read()
    for fl in flags:
        out("table_from_bytes", f"{name}-flag{fl}", bytes([fl]) + tbl + QUERIES)


# --- WAV ----------------------------------------------------------------------------------
def wav(samples, channels=1, bits=16, fmt=1, rate=12000):
    if fmt == 3:
        data = b"".join(struct.pack("<f", s) for s in samples)
    elif bits == 8:
        data = bytes(int(128 + 127 * s) & 0xFF for s in samples)
    elif bits == 16:
        data = b"".join(struct.pack("<h", int(32000 * s)) for s in samples)
    elif bits == 24:
        data = b"".join(struct.pack("<i", int(8e6 * s))[:3] for s in samples)
    else:
        data = b"".join(struct.pack("<i", int(2e9 * s)) for s in samples)
    block = channels * bits // 8
    fmt_chunk = struct.pack("<HHIIHH", fmt, channels, rate, rate * block, block, bits)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt_chunk)) + fmt_chunk
    body += b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


out("recordings", "wav-16-mono", bytes([0x00]) + wav(signal(200)))
out("recordings", "wav-8-mono-blocks", bytes([0x80, 7]) + wav(signal(100), bits=8))
out("recordings", "wav-24", bytes([0x20]) + wav(signal(60), bits=24))
out("recordings", "wav-32", bytes([0x00]) + wav(signal(60), bits=32))
out("recordings", "wav-float-stereo-ch1", bytes([0x08]) + wav(signal(120), channels=2, bits=32, fmt=3))

# --- CSV ----------------------------------------------------------------------------------
rows = "\n".join(f"{i / 12000:.8f},{s:.6f},{-s:.4f}" for i, s in enumerate(signal(80)))
out("recordings", "csv-header-time", bytes([0x01]) + ("time,accel,neg\n" + rows + "\n").encode())
out("recordings", "csv-plain", bytes([0x21]) + "\n".join(f"{s:.5f}" for s in signal(60)).encode())
out(
    "recordings",
    "csv-semicolon-quoted-blocks",
    bytes([0x85, 3]) + ('# comment\n"t";"x"\n' + "".join(f'{i * 0.001};"{s:.3f}"\r\n' for i, s in enumerate(signal(40)))).encode(),
)
out("recordings", "csv-tab-col1", bytes([0x29]) + "\n".join(f"{i}\t{s:.4f}" for i, s in enumerate(signal(40))).encode())


# --- NPY ----------------------------------------------------------------------------------
def npy(descr, shape, data, fortran=False, version=1):
    shape_s = "(" + "".join(f"{d}, " if len(shape) == 1 else f"{d}," for d in shape).rstrip(",") + ")"
    if len(shape) == 1:
        shape_s = f"({shape[0]},)"
    else:
        shape_s = "(" + ", ".join(str(d) for d in shape) + ")"
    header = f"{{'descr': '{descr}', 'fortran_order': {fortran}, 'shape': {shape_s}, }}"
    pre = 10 if version == 1 else 12
    pad = (64 - (pre + len(header) + 1) % 64) % 64
    header = (header + " " * pad + "\n").encode()
    if version == 1:
        head = b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header))
    else:
        head = b"\x93NUMPY\x02\x00" + struct.pack("<I", len(header))
    return head + header + data


sig = signal(64)
out("recordings", "npy-f4", bytes([0x22]) + npy("<f4", (64,), b"".join(struct.pack("<f", s) for s in sig)))
out(
    "recordings",
    "npy-f8-2d-col1",
    bytes([0x2A]) + npy("<f8", (32, 2), b"".join(struct.pack("<dd", s, -s) for s in sig[:32])),
)
out(
    "recordings",
    "npy-i2-fortran-v2-blocks",
    bytes([0xA2, 5]) + npy("<i2", (16, 2), b"".join(struct.pack("<h", int(1000 * s)) for s in sig[:32]), fortran=True, version=2),
)
out("recordings", "npy-i4-big", bytes([0x22]) + npy(">i4", (20,), b"".join(struct.pack(">i", int(1e5 * s)) for s in sig[:20])))


# --- MAT (Level 5) ------------------------------------------------------------------------
def el(ty, data):
    if 0 < len(data) <= 4:
        return struct.pack("<HH", ty, len(data)) + data + b"\0" * (4 - len(data))
    pad = (8 - len(data) % 8) % 8
    return struct.pack("<II", ty, len(data)) + data + b"\0" * pad


def matrix(cls, dims, name, body):
    flags = el(6, struct.pack("<II", cls, 0))
    d = el(5, b"".join(struct.pack("<i", x) for x in dims))
    n = el(1, name.encode())
    inner = flags + d + n + body
    return struct.pack("<II", 14, len(inner)) + inner


def doubles(name, v):
    return matrix(6, [len(v), 1], name, el(9, b"".join(struct.pack("<d", x) for x in v)))


def double_u8(name, v):
    return matrix(6, [1, 1], name, el(2, bytes([v])))


def chars(name, s):
    return matrix(4, [1, len(s)], name, el(4, b"".join(struct.pack("<H", ord(c)) for c in s)))


def structure(name, fields):
    names = b"".join(f.encode().ljust(32, b"\0") for f, _ in fields)
    body = el(5, struct.pack("<i", 32)) + el(1, names)
    for _, v in fields:
        body += v
    return matrix(2, [1, 1], name, body)


def matfile(vars_, compress=False):
    text = b"MATLAB 5.0 MAT-file, Platform: fuzz seed".ljust(116, b" ")
    header = text + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"
    body = b""
    for v in vars_:
        if compress:
            z = zlib.compress(v)
            body += struct.pack("<II", 15, len(z)) + z
        else:
            body += v
    return header + body


cwru = [doubles("X097_DE_time", signal(50)), doubles("X097_FE_time", signal(10)), double_u8("X097RPM", 250)]
out("recordings", "mat-cwru", bytes([0x03]) + matfile(cwru))
out("recordings", "mat-cwru-compressed-fs", bytes([0x13]) + matfile(cwru + [double_u8("fs", 200)], compress=True))
mfpt = structure(
    "bearing",
    [("sr", doubles("", [48828.0])), ("gs", doubles("", signal(60))), ("load", chars("", "270")), ("rate", doubles("", [25.0]))],
)
out("recordings", "mat-mfpt-struct", bytes([0x0F]) + matfile([mfpt]))
out("recordings", "mat-mfpt-compressed-blocks", bytes([0x8F, 16]) + matfile([mfpt], compress=True))
out(
    "recordings",
    "mat-bigendian",
    bytes([0x23])
    + (b"MATLAB 5.0 MAT-file".ljust(116, b" ") + b"\0" * 8 + struct.pack(">H", 0x0100) + b"MI")
    + struct.pack(">II", 14, 0),
)
