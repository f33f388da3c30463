#!/usr/bin/env python3
"""Where the firmware image's instructions go, from a QEMU execution log.

QEMU (Debian's ships no TCG plugins) logs each translated block's instructions once
(`-d in_asm`) and each execution of a block (`-d exec,nochain`). An instruction's count is
the executions of the block that holds it; `arm-none-eabi-addr2line -i` maps it to its
source line through the inlining chain. `firmware/profile.sh` runs the image and this.

Usage: profile.py LOG IMAGE SAMPLES [--lines N]
Prints, per sample (SAMPLES: the samples the run processed, every scenario and mode together):
the functions (symbols) with the most instructions, then the estimator-core source lines
(innermost estimator-core frame), then `estimate()`'s split (its first call).
"""
import collections
import re
import subprocess
import sys


def parse(log_path):
    """Instructions executed per address, and the run of symbols in execution order."""
    blocks, executions = {}, collections.Counter()
    runs, last, acc = [], None, 0
    start = None
    with open(log_path, errors="replace") as log:
        for line in log:
            if line.startswith("Trace 0:"):
                at = line.index("[")
                pc = int(line[at + 10:at + 18], 16)
                executions[pc] += 1
                symbol = line[line.index("]", at) + 2:].strip()
                n = len(blocks.get(pc, (pc,)))
                if symbol != last:
                    if last is not None:
                        runs.append((last, acc))
                    last, acc = symbol, 0
                acc += n
            elif line.startswith("IN:"):
                start = None
            elif line.startswith("0x") and ":  " in line:
                pc = int(line[2:10], 16)
                if start is None:
                    start = pc
                    blocks[start] = []
                blocks[start].append(pc)
    runs.append((last, acc))
    counts = collections.Counter()
    for pc, n in executions.items():
        for insn in blocks.get(pc, [pc]):
            counts[insn] += n
    return counts, runs


def source_lines(image, addresses):
    """addr2line's inlining chain (function, file:line pairs, innermost first) per address."""
    out = subprocess.run(
        ["arm-none-eabi-addr2line", "-e", image, "-i", "-f", "-C", "-a"]
        + [hex(a) for a in addresses],
        capture_output=True, text=True, check=True).stdout.splitlines()
    chains, pc = {}, None
    for line in out:
        if line.startswith("0x"):
            pc = int(line, 16)
            chains[pc] = []
        elif pc is not None and line:
            chains[pc].append(line)
    return {pc: list(zip(c[0::2], c[1::2])) for pc, c in chains.items()}


def estimate_split(runs):
    """`estimate()`'s first call: from the handler's `serve_estimate` back to `SysTick`
    (the first `serve_estimate` that calls on: on the other ticks none was asked for)."""
    start = next((i for i, (s, _) in enumerate(runs[:-1])
                  if "serve_estimate" in s and runs[i + 1][0] != "SysTick"), None)
    if start is None:
        return None
    groups = collections.Counter()
    caller = None
    for symbol, n in runs[start:]:
        if symbol == "SysTick":
            break
        soft = symbol.startswith("__aeabi") or "compiler_builtins" in symbol or "libm" in symbol
        name = caller if soft and caller else symbol
        if not soft:
            caller = symbol
        if any(k in name for k in ("Table2at", "bracket", "Curve3new", "corner_limit", "5gamma")):
            groups["building the curves (Table::at)"] += n
        elif any(k in name for k in ("SizeCurve", "Curve5point", "Curve6invert", "e_node",
                                     "size_at", "e_point")):
            groups["inversions and curve points"] += n
        elif "stats" in name:
            groups["interval statistics"] += n
        else:
            groups["the rest"] += n
    return groups


def main():
    log, image, samples = sys.argv[1], sys.argv[2], int(sys.argv[3])
    top = int(sys.argv[sys.argv.index("--lines") + 1]) if "--lines" in sys.argv else 30
    counts, runs = parse(log)
    per_symbol = collections.Counter()
    for symbol, n in runs:
        per_symbol[symbol] += n
    print(f"per sample, by function ({samples} samples):")
    for symbol, n in per_symbol.most_common(12):
        print(f"{n / samples:8.2f}  {symbol[-100:]}")
    chains = source_lines(image, sorted(counts))
    per_line = collections.Counter()
    for pc, n in counts.items():
        for function, loc in chains.get(pc, []):
            if "estimator-core/src" in loc:
                per_line[re.sub(r".*estimator-core/src/", "", loc)] += n
                break
    print("\nper sample, by estimator-core source line (innermost estimator-core frame):")
    for loc, n in per_line.most_common(top):
        print(f"{n / samples:8.2f}  {loc}")
    split = estimate_split(runs)
    if split:
        total = sum(split.values())
        print(f"\nestimate() (first call): {total} instructions")
        for name, n in split.most_common():
            print(f"{n:8d}  {100 * n / total:3.0f} %  {name}")


if __name__ == "__main__":
    main()
