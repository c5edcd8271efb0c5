#!/usr/bin/env python3
"""The IK kernel's instruction mix per pose, and the bounds on its time that the machine sets.

Inputs are two instruction histograms of bench/ik_instructions.cpp written by
bench/tools/step_count.c (--histogram) at two pose counts: their difference over the difference of
the pose counts cancels the call's set-up, as the plain count does. Each instruction is classed by
its mnemonic (objdump of the same binary). With --throughput (the output of
bench/tools/zmm_throughput.cpp, measured in the same minutes) it also prints, for each execution
unit, the time per pose that unit alone needs for the mix: the kernel cannot run faster than the
largest of them, and --measured (ns per pose of the kernel, in cache) says how far it is from that.

  for n in 64 128; do BEZGA_SIMD=avx512 OMP_NUM_THREADS=1 build/step_count --histogram build/mix$n.txt \\
      build/release/bench/ik_instructions abb-irb2400 $n; done
  python3 bench/tools/instruction_mix.py build/release/bench/ik_instructions build/mix64.txt 64 build/mix128.txt 128 \\
      --throughput build/zmm_throughput.txt --measured 69.0
"""

import argparse
import re
import subprocess
import sys
from collections import Counter

# Mnemonic classes, first match wins. The unit a class runs on is what the pair measurements of
# zmm_throughput.cpp show (on the Zen 4 here: compares take the multiply pipes, shuffles take
# both the multiply and the add pipes, the divider is its own unit).
CLASSES = [
    ("divide", r"^vdiv"),
    ("square root", r"^vsqrt"),
    ("multiply / FMA", r"^(vmul|vfn?m(add|sub))"),
    ("add / sub / min / max", r"^(vadd|vsub|vmin|vmax)"),
    ("compare to mask", r"^(vcmp|vfpclass)"),
    ("shuffle", r"^(vshuf|valign|vunpck|vperm|vinsert|vextract|vmovddup)"),
    ("blend / logic", r"^(vblendm|vpblendm|vand|vor|vxor|vpand|vpor|vpxor|vpternlog|vrndscale)"),
    ("mask register", r"^k"),
    # Broadcasts bring one value from memory or a general register into every lane.
    ("vector move / load / store", r"^(vmov|vbroadcast|vpbroadcast)"),
]


def disassembly(binary):
    out = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", "-M", "intel", binary], check=True, capture_output=True, text=True
    ).stdout
    table = {}
    for line in out.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\s+(\S+)\s*(.*)", line)
        if m:
            table[int(m.group(1), 16)] = (m.group(2), m.group(3))
    return table


def histogram(path):
    with open(path) as f:
        return {int(a, 16): int(c) for a, c in (line.split() for line in f)}


def classify(mnemonic):
    for name, pattern in CLASSES:
        if re.search(pattern, mnemonic):
            return name
    return "scalar / integer / branch"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("binary")
    ap.add_argument("low_histogram")
    ap.add_argument("low_poses", type=int)
    ap.add_argument("high_histogram")
    ap.add_argument("high_poses", type=int)
    ap.add_argument("--throughput", help="zmm_throughput's output: ns per instruction")
    ap.add_argument("--measured", type=float, help="the kernel's ns per pose, in cache, for the comparison")
    args = ap.parse_args()
    if args.high_poses <= args.low_poses:
        sys.exit("high_poses must exceed low_poses")
    table = disassembly(args.binary)
    low, high = histogram(args.low_histogram), histogram(args.high_histogram)
    per_pose = Counter()
    loads = stores = zmm = 0.0
    scale = 1.0 / (args.high_poses - args.low_poses)
    for address in set(low) | set(high):
        count = (high.get(address, 0) - low.get(address, 0)) * scale
        if count == 0 or address not in table:
            continue
        mnemonic, operands = table[address]
        per_pose[classify(mnemonic)] += count
        zmm += count if "zmm" in operands else 0
        if "PTR" in operands:
            if "PTR" in operands.split(",")[0] and not mnemonic.startswith(("vcmp", "cmp", "test")):
                stores += count
            else:
                loads += count
    total = sum(per_pose.values())
    print(f"instructions per pose: {total:.1f} ({zmm:.1f} on zmm registers, 8 poses each)")
    for name, count in per_pose.most_common():
        print(f"  {name:28s} {count:6.1f}")
    print(f"  {'(of these, loads)':28s} {loads:6.1f}")
    print(f"  {'(of these, stores)':28s} {stores:6.1f}")
    if not args.throughput:
        return 0
    t = {}
    with open(args.throughput) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                name, value = line.rsplit(None, 1)
                t[name.strip()] = float(value)
    c = per_pose
    # ns per pose each unit needs on its own.
    units = {
        "multiply pipes (mul, FMA, compare, shuffle)": (c["multiply / FMA"] + c["compare to mask"] + c["shuffle"])
        * t["fma"],
        "add pipes (add, min, max, shuffle)": (c["add / sub / min / max"] + c["shuffle"]) * t["add"],
        "divider (divide, square root)": c["divide"] * t["div"] + c["square root"] * t["sqrt"],
        "stores (64-byte)": stores * t["store"],
    }
    print("time per pose each unit needs alone (ns):")
    for name, ns in units.items():
        print(f"  {name:45s} {ns:6.1f}")
    bound = max(units.values())
    print(f"  the kernel cannot run in less than {bound:.1f} ns per pose ({1e3 / bound:.1f} M poses/s) on this mix")
    if args.measured:
        print(
            f"  measured {args.measured:.1f} ns per pose, {args.measured / bound:.2f}x that limit: the busiest unit"
            f" is busy {bound / args.measured:.0%} of the time"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
