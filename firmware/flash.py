#!/usr/bin/env python3
"""Whose code the firmware image's flash holds, by the source of every instruction.

Every instruction of `.text` is mapped through its inlining chain
(`arm-none-eabi-addr2line -i`, from the image's debug information) and counted, in bytes,
for the first of these that any frame of its chain belongs to:

  estimator  estimator-core's source (its own functions, and everything inlined into
             them, such as `core` slice and float methods)
  libm       the maths library (called by the estimator: filter design, logarithms)
  builtins   compiler-builtins (software `f64`, 64-bit division, memcpy and memset)
  app        firmware/src (the application: scenario, semihosting report, measurement)
  other      the rest (core::fmt, cortex-m-rt, semihosting, panic handler)

Usage: flash.py IMAGE [--symbols N]
Prints `estimator=N libm=N builtins=N app=N other=N` (bytes; their sum is `.text`), then,
with --symbols, the N symbols holding the most estimator code.
"""
import bisect
import collections
import re
import subprocess
import sys


def run(*args):
    return subprocess.run(args, capture_output=True, text=True, check=True).stdout


def text_section(image):
    """(start, end) of `.text`."""
    for line in run("arm-none-eabi-size", "-A", image).splitlines():
        fields = line.split()
        if fields and fields[0] == ".text":
            return int(fields[2]), int(fields[2]) + int(fields[1])
    sys.exit("flash.py: no .text in " + image)


def instructions(image, start, end):
    """Address and size in bytes of every instruction (and literal) in `.text`."""
    dis = run("arm-none-eabi-objdump", "-d", "--section=.text", "--no-show-raw-insn", image)
    addrs = sorted({int(m.group(1), 16) for m in re.finditer(r"^\s+([0-9a-f]+):\s", dis, re.M)})
    return [(a, b - a) for a, b in zip(addrs, addrs[1:] + [end]) if start <= a < end]


def chains(image, addrs):
    """The source files of each address's inlining chain."""
    out = run("arm-none-eabi-addr2line", "-e", image, "-i", "-a", *[hex(a) for a in addrs])
    files, pc = {}, None
    for line in out.splitlines():
        if line.startswith("0x"):
            pc = int(line, 16)
            files[pc] = []
        elif pc is not None:
            files[pc].append(line)
    return files


def owner(chain):
    for part, marks in (("estimator", ("estimator-core/src",)),
                        ("libm", ("/libm-", "/libm/")),
                        ("builtins", ("compiler_builtins", "compiler-builtins")),
                        ("app", ("firmware/src",))):
        if any(m in f for f in chain for m in marks):
            return part
    return "other"


def symbols(image):
    """Function symbols as sorted (start, size, name)."""
    rows = []
    for line in run("arm-none-eabi-nm", "-S", "-C", image).splitlines():
        fields = line.split(None, 3)
        if len(fields) == 4 and fields[2] in "tTwW":
            rows.append((int(fields[0], 16) & ~1, int(fields[1], 16), fields[3].strip()))
    return sorted(rows)


def main():
    image = sys.argv[1]
    top = int(sys.argv[sys.argv.index("--symbols") + 1]) if "--symbols" in sys.argv else 0
    start, end = text_section(image)
    insns = instructions(image, start, end)
    files = chains(image, [a for a, _ in insns])
    parts = collections.Counter({k: 0 for k in ("estimator", "libm", "builtins", "app", "other")})
    by_symbol = collections.Counter()
    syms = symbols(image)
    starts = [s for s, _, _ in syms]
    for addr, size in insns:
        part = owner(files.get(addr, []))
        parts[part] += size
        if part == "estimator" and top:
            i = bisect.bisect_right(starts, addr) - 1
            name = syms[i][2] if i >= 0 and addr < syms[i][0] + syms[i][1] else "?"
            by_symbol[name] += size
    print(" ".join(f"{k}={v}" for k, v in parts.items()))
    for name, size in by_symbol.most_common(top):
        print(f"{size:7d}  {name[:110]}")


if __name__ == "__main__":
    main()
