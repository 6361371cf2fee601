#!/usr/bin/python3
"""Recording formats side by side (issue 11): the paper run (paper.yaml,
30 s, lockstep, one process) recorded as CSV and as MCAP (zstd with
indexes - the default -, zstd without indexes, lz4, uncompressed). Each variant runs
--repeat times, interleaved, so the machine's noise hits all alike; the
table reports the median wall time, the ratio to CSV, and the file size and
its ratio to the CSV's.

Usage: scripts/bench_recording.py [--repeat 5] [--sbw build/sbw]
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MCAP = ["--set", "components.recorder.params.format=mcap"]
VARIANTS = [
    ("csv", []),
    ("mcap zstd, indexed (default)", MCAP),
    ("mcap zstd, no index", MCAP + ["--set", "components.recorder.params.index=false"]),
    ("mcap lz4, indexed", MCAP + ["--set", "components.recorder.params.compression=lz4"]),
    ("mcap uncompressed, indexed", MCAP + ["--set", "components.recorder.params.compression=none"]),
]


def run(sbw, extra, out):
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    subprocess.run([sbw, "run", os.path.join(ROOT, "deployment", "paper.yaml"), "--out", out, "--quiet"] + extra,
                   check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    files = [f for f in os.listdir(out) if f.startswith("recording.")]
    return wall, os.path.getsize(os.path.join(out, files[0]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--sbw", default=os.path.join(ROOT, "build", "sbw"))
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="sbw_bench_recording_")
    walls = {name: [] for name, _ in VARIANTS}
    sizes = {}
    try:
        for r in range(args.repeat):
            for name, extra in VARIANTS:
                wall, size = run(args.sbw, extra, os.path.join(work, "run"))
                walls[name].append(wall)
                sizes[name] = size
            print(f"round {r + 1}/{args.repeat} done", file=sys.stderr)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    csv_wall = statistics.median(walls["csv"])
    csv_size = sizes["csv"]
    print(f"paper.yaml, 30 s simulated, {args.repeat} interleaved runs per variant (median wall time of sbw run)")
    print(f"| format | wall [s] | time / CSV | size [MB] | size / CSV |")
    print(f"|---|---|---|---|---|")
    for name, _ in VARIANTS:
        w = statistics.median(walls[name])
        print(f"| {name} | {w:.3f} | {w / csv_wall:.2f} | {sizes[name] / 1e6:.1f} | {sizes[name] / csv_size:.2f} |")


if __name__ == "__main__":
    main()
