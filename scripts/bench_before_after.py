#!/usr/bin/python3
"""Side-by-side benchmark of two builds of the project (before / after a change).

Runs `bench_paper_scenario` of each build alternately, `--rounds` times, so
that both see the same machine load, and reports per benchmark the median and
the minimum wall time of each build and their ratios (after / before). With
--instructions it also counts the instructions of one run of each under
`valgrind --tool=callgrind`, which is repeatable whatever the machine load.

Each build reads the deployment files of its own source tree, so the before
build must be a checkout of its own, for example:
  git worktree add /tmp/sbw_before <commit> && cmake -S /tmp/sbw_before -B /tmp/sbw_before/build \\
      -G Ninja -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/sbw_before/build -j2 --target bench_paper_scenario

Usage: scripts/bench_before_after.py --before /tmp/sbw_before/build --after build
       [--filter BM_PaperScenario] [--rounds 5] [--instructions]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import tempfile


def run_bench(binary, flt):
    out = subprocess.run([binary, "--benchmark_filter=" + flt, "--benchmark_format=json"],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, check=True).stdout
    return {b["name"]: b["real_time"] for b in json.loads(out)["benchmarks"]}


def instructions(binary, flt):
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + os.path.join(d, "cg"), binary,
                            "--benchmark_filter=" + flt, "--benchmark_min_time=0.0001"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, check=True)
        return int(re.search(r"Collected : (\d+)", r.stderr).group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", required=True, help="build directory of the before version")
    ap.add_argument("--after", required=True, help="build directory of the after version")
    ap.add_argument("--filter", default="BM_PaperScenario")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--instructions", action="store_true")
    args = ap.parse_args()
    binaries = {"before": os.path.join(args.before, "bench_paper_scenario"),
                "after": os.path.join(args.after, "bench_paper_scenario")}
    times = {"before": {}, "after": {}}
    for i in range(args.rounds):
        for which in ("before", "after") if i % 2 == 0 else ("after", "before"):
            print("round %d/%d: %s" % (i + 1, args.rounds, which), flush=True)
            for name, t in run_bench(binaries[which], args.filter).items():
                times[which].setdefault(name, []).append(t)
    print()
    print("| benchmark | before median (min) | after median (min) | after/before: median, min |")
    print("|---|---|---|---|")
    for name in times["before"]:
        b, a = times["before"][name], times["after"].get(name)
        if not a:
            continue
        print("| %s | %.1f (%.1f) ms | %.1f (%.1f) ms | %.3f, %.3f |" % (
            name, statistics.median(b), min(b), statistics.median(a), min(a),
            statistics.median(a) / statistics.median(b), min(a) / min(b)))
    if args.instructions:
        print()
        print("| benchmark | instructions before | after | after/before |")
        print("|---|---|---|---|")
        for name in times["before"]:
            flt = "^" + re.escape(name.split("/min_time")[0]) + "(/|$)"
            ib, ia = instructions(binaries["before"], flt), instructions(binaries["after"], flt)
            print("| %s | %d | %d | %.4f |" % (name, ib, ia, ia / ib))


if __name__ == "__main__":
    main()
