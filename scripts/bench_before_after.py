#!/usr/bin/python3
"""Side-by-side benchmark of two builds of the project (before / after a change).

Runs `bench_paper_scenario` of each build alternately, `--rounds` times, so
that both see the same machine load, and reports per benchmark the median and
the minimum wall time of each build and their ratios (after / before). With
--instructions it also counts the instructions of one whole `sbw run
deployment/paper.yaml` of each under `valgrind --tool=callgrind`, which is
repeatable whatever the machine load.

Each build reads the deployment files of its own source tree, so the before
build must be a checkout of its own, for example:
  git worktree add /tmp/sbw_before <commit> && cmake -S /tmp/sbw_before -B /tmp/sbw_before/build \\
      -G Ninja -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/sbw_before/build -j2 --target bench_paper_scenario

With --launch DEPLOYMENT it also runs `sbw launch` of that deployment (in
lockstep, --duration seconds, a DDS domain of its own) with each build, in
the same alternation, and compares the launch's wall time and its time from
the launch to step 0 (launch_to_step0_seconds of summary.json).

--setup-instructions PROCESS counts (callgrind) the instructions of `sbw
process PROCESS` of the --launch deployment alone, up to its bounded wait for
peers that never come (dds.match_timeout 1 s): what a process does before
step 0 apart from discovery - loading, building its graph, its DDS entities.

--log FILE appends the tables to FILE (docs/benchmarks/performance.md) under
a heading with the date, both commits and the machine.

Usage: scripts/bench_before_after.py --before /tmp/sbw_before/build --after build
       [--filter BM_PaperScenario] [--rounds 5] [--instructions]
       [--launch deployment/paper-distributed.yaml [--duration 5]] [--log docs/benchmarks/performance.md]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import shutil
import tempfile
import time


def run_bench(binary, flt):
    out = subprocess.run([binary, "--benchmark_filter=" + flt, "--benchmark_format=json"],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, check=True).stdout
    return {b["name"]: b["real_time"] for b in json.loads(out)["benchmarks"]}


def run_launch(build, deployment, duration, domain):
    """(wall seconds of `sbw launch`, launch_to_step0_seconds) of one launch with this build."""
    tree = os.path.dirname(os.path.abspath(build))  # each build runs its own tree's deployment file
    out = tempfile.mkdtemp(prefix="sbw_bench_launch_")
    try:
        start = time.monotonic()
        subprocess.run([os.path.join(build, "sbw"), "launch", os.path.join(tree, deployment), "--out", out,
                        "--duration", str(duration), "--domain-id", str(domain), "--quiet"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        wall = time.monotonic() - start
        with open(os.path.join(out, "summary.json")) as f:
            return wall, json.load(f)["launch_to_step0_seconds"]
    finally:
        shutil.rmtree(out, ignore_errors=True)


def commit_of(build):
    tree = os.path.dirname(os.path.abspath(build))
    r = subprocess.run(["git", "-C", tree, "rev-parse", "--short", "HEAD"], stdout=subprocess.PIPE, text=True)
    return r.stdout.strip() or "?"


def machine():
    cpu = "?"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    return "%s, %d CPUs, kernel %s" % (cpu, os.cpu_count(), os.uname().release)


def setup_instructions(build, deployment, process, domain):
    tree = os.path.dirname(os.path.abspath(build))
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + os.path.join(d, "cg"),
                            os.path.join(build, "sbw"), "process", process, "--deployment",
                            os.path.join(tree, deployment), "--out", os.path.join(d, "out"), "--domain-id",
                            str(domain), "--set", "dds.match_timeout=1", "--quiet"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        return int(re.search(r"Collected : (\d+)", r.stderr).group(1))


def run_instructions(build):
    """Instructions of one whole `sbw run deployment/paper.yaml` (30 s simulated, files written): a fixed
    amount of work, unlike a Google Benchmark run, whose iteration count follows the time it took."""
    tree = os.path.dirname(os.path.abspath(build))
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + os.path.join(d, "cg"),
                            os.path.join(build, "sbw"), "run", os.path.join(tree, "deployment/paper.yaml"),
                            "--out", os.path.join(d, "out"), "--quiet"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, check=True)
        return int(re.search(r"Collected : (\d+)", r.stderr).group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", required=True, help="build directory of the before version")
    ap.add_argument("--after", required=True, help="build directory of the after version")
    ap.add_argument("--filter", default="BM_PaperScenario")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--instructions", action="store_true")
    ap.add_argument("--launch", help="also compare `sbw launch` of this deployment (relative to each tree)")
    ap.add_argument("--duration", type=float, default=5.0, help="simulated seconds of each launch")
    ap.add_argument("--domain", type=int, default=88, help="DDS domain of the launches")
    ap.add_argument("--setup-instructions", metavar="PROCESS",
                    help="count the instructions of this process's setup with each build (needs --launch)")
    ap.add_argument("--log", help="append the tables to this Markdown file")
    args = ap.parse_args()
    binaries = {"before": os.path.join(args.before, "bench_paper_scenario"),
                "after": os.path.join(args.after, "bench_paper_scenario")}
    builds = {"before": args.before, "after": args.after}
    times = {"before": {}, "after": {}}
    launches = {"before": [], "after": []}
    for i in range(args.rounds):
        for which in ("before", "after") if i % 2 == 0 else ("after", "before"):
            print("round %d/%d: %s" % (i + 1, args.rounds, which), flush=True)
            for name, t in run_bench(binaries[which], args.filter).items():
                times[which].setdefault(name, []).append(t)
            if args.launch:
                launches[which].append(run_launch(builds[which], args.launch, args.duration, args.domain))
    lines = ["| benchmark | before median (min) | after median (min) | after/before: median, min |", "|---|---|---|---|"]
    for name in times["before"]:
        b, a = times["before"][name], times["after"].get(name)
        if not a:
            continue
        lines.append("| %s | %.1f (%.1f) ms | %.1f (%.1f) ms | %.3f, %.3f |" % (
            name, statistics.median(b), min(b), statistics.median(a), min(a),
            statistics.median(a) / statistics.median(b), min(a) / min(b)))
    if args.launch:
        for k, label in ((0, "`sbw launch %s --duration %g`: wall" % (args.launch, args.duration)),
                         (1, "the same: launch to step 0")):
            b = [x[k] for x in launches["before"]]
            a = [x[k] for x in launches["after"]]
            lines.append("| %s | %.3f (%.3f) s | %.3f (%.3f) s | %.3f, %.3f |" % (
                label, statistics.median(b), min(b), statistics.median(a), min(a),
                statistics.median(a) / statistics.median(b), min(a) / min(b)))
    if args.setup_instructions and args.launch:
        ib = setup_instructions(args.before, args.launch, args.setup_instructions, args.domain)
        ia = setup_instructions(args.after, args.launch, args.setup_instructions, args.domain)
        lines += ["", "| setup of `sbw process %s` (%s), up to the wait for peers | instructions before | after | "
                  "after/before |" % (args.setup_instructions, args.launch), "|---|---|---|---|",
                  "| callgrind | %d | %d | %.4f |" % (ib, ia, ia / ib)]
    if args.instructions:
        ib, ia = run_instructions(args.before), run_instructions(args.after)
        lines += ["", "| one `sbw run deployment/paper.yaml` | instructions before | after | after/before |",
                  "|---|---|---|---|", "| callgrind | %d | %d | %.4f |" % (ib, ia, ia / ib)]
    print()
    print("\n".join(lines))
    if args.log:
        heading = "## Before / after: %s against %s (%s)" % (commit_of(args.after), commit_of(args.before),
                                                            time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
        with open(args.log, "a") as f:
            f.write("\n%s\n\n`scripts/bench_before_after.py`, %d alternating rounds, on %s.\n\n%s\n" % (
                heading, args.rounds, machine(), "\n".join(lines)))
        print("appended to", args.log)


if __name__ == "__main__":
    main()
