#!/usr/bin/python3
"""The cost of fault application, measured side by side in one run.

Runs BM_FaultCost of build/bench_paper_scenario: the 30 s paper scenario
without files, without (faults:0) and with (faults:1) five faults of four
categories configured, each active half of the time - repetitions randomly
interleaved - and reports the medians, the minima and their ratio.

With --instructions it also counts the instructions of the executor's run
loop of one run of each under valgrind (callgrind): repeatable whatever the
machine load, which wall times on a shared VM are not.

Usage: scripts/bench_faults.py [--build build] [--repetitions 10] [--instructions]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--repetitions", type=int, default=10)
    ap.add_argument("--instructions", action="store_true")
    args = ap.parse_args()
    out = subprocess.run([os.path.join(args.build, "bench_paper_scenario"), "--benchmark_filter=BM_FaultCost",
                          "--benchmark_repetitions=%d" % args.repetitions, "--benchmark_enable_random_interleaving=true",
                          "--benchmark_format=json"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                         check=True).stdout
    times = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        times.setdefault(b["run_name"], []).append(b["real_time"])
    without = next(v for k, v in times.items() if "faults:0" in k)
    with_faults = next(v for k, v in times.items() if "faults:1" in k)
    print("| configuration | median | min |")
    print("|---|---|---|")
    print("| paper scenario, 30 s, no files | %.1f ms | %.1f ms |" % (statistics.median(without), min(without)))
    print("| the same with five faults | %.1f ms | %.1f ms |" % (statistics.median(with_faults), min(with_faults)))
    print("| ratio | %.3f | %.3f |" % (statistics.median(with_faults) / statistics.median(without),
                                      min(with_faults) / min(without)))
    if args.instructions:
        counts = [run_loop_instructions(args.build, f) for f in (0, 1)]
        print()
        print("| instructions of the run loop (callgrind) | without | with five faults | ratio |")
        print("|---|---|---|---|")
        print("| Executor::run | %d | %d | %.4f |" % (counts[0], counts[1], counts[1] / counts[0]))


def run_loop_instructions(build, faults):
    """Inclusive instructions of sbw::Executor::run in one run (deployment loading excluded)."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "cg")
        subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out,
                        os.path.join(build, "bench_paper_scenario"), "--benchmark_filter=BM_FaultCost/faults:%d" % faults,
                        "--benchmark_min_time=0.0001"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        text = subprocess.run(["callgrind_annotate", "--inclusive=yes", out], stdout=subprocess.PIPE, text=True,
                              check=True).stdout
        m = re.search(r"^\s*([\d,]+) .*sbw::Executor::run\(", text, re.M)
        return int(m.group(1).replace(",", ""))


if __name__ == "__main__":
    main()
