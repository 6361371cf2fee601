#!/usr/bin/python3
"""Campaign throughput, measured side by side in one run (issue 12).

1. `sbw campaign` of N runs of the 30 s paper scenario (repeat: N, derived
   seeds, metrics only, RK4 at 5 substeps as in the campaigns) with 2 workers;
2. the same N runs as N sequential `sbw run` processes (each writing its
   summary and a recording of the `tracking` topic only: the least a user
   running them one by one gets);
3. the same campaign with 1 worker: parallel efficiency = T(1) / (2 T(2));
4. a smaller campaign at 10 substeps (the paper deployment's), for the
   per-run cost the 5-substep setting saves;
5. a campaign over DDS (`transport: dds`, deployment/paper-distributed.yaml,
   one process per component, lockstep), runs per minute.

Usage: scripts/bench_campaign.py [--build build] [--runs 1000] [--dds-runs 6] [--dds-duration 5]
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def campaign_file(d, name, runs, substeps, base="paper.yaml", extra=""):
    path = os.path.join(d, name + ".yaml")
    with open(path, "w") as f:
        f.write("name: %s\nbase: %s\nset: {components.plant.params.substeps: %d%s}\nrepeat: %d\ngolden: false\n"
                "keep: metrics\n" % (name, os.path.join(ROOT, "deployment", base), substeps, extra, runs))
    return path


def timed(cmd, **kw):
    start = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, **kw)
    return time.monotonic() - start


def campaign(sbw, d, name, runs, substeps, jobs, base="paper.yaml", extra="", extra_yaml=""):
    path = campaign_file(d, name, runs, substeps, base, extra)
    if extra_yaml:
        with open(path, "a") as f:
            f.write(extra_yaml)
    out = os.path.join(d, name + "-out")
    wall = timed([sbw, "campaign", path, "--out", out, "--jobs", str(jobs), "--quiet", "--no-report"])
    rows = subprocess.run(["sqlite3", os.path.join(out, "campaign.sqlite"),
                           "SELECT verdict, count(*) FROM runs GROUP BY verdict"], check=True,
                          stdout=subprocess.PIPE, text=True).stdout.split()
    return wall, ", ".join(r.replace("|", ": ") for r in rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--dds-runs", type=int, default=6)
    ap.add_argument("--dds-duration", type=float, default=5.0)
    args = ap.parse_args()
    sbw = os.path.join(args.build, "sbw")
    n = args.runs
    with tempfile.TemporaryDirectory(prefix="sbw_bench_campaign") as d:
        def say(msg):
            print(msg, file=sys.stderr, flush=True)

        say("campaign, %d runs, 2 workers ..." % n)
        t2, v2 = campaign(sbw, d, "two", n, 5, 2)
        say("  %.1f s (%s); %d sequential sbw run ..." % (t2, v2, n))
        start = time.monotonic()
        for i in range(n):
            out = os.path.join(d, "seq")
            subprocess.run([sbw, "run", os.path.join(ROOT, "deployment", "paper.yaml"), "--out", out, "--quiet",
                            "--seed", str(i + 1), "--set", "components.plant.params.substeps=5",
                            "--set", "components.recorder.params.topics=[tracking]"],
                           check=True, stdout=subprocess.DEVNULL)
            shutil.rmtree(out)
            if (i + 1) % max(1, n // 10) == 0:
                say("  %d/%d" % (i + 1, n))
        tseq = time.monotonic() - start
        say("  %.1f s; campaign, 1 worker ..." % tseq)
        t1, v1 = campaign(sbw, d, "one", n, 5, 1)
        say("  %.1f s; campaign at 10 substeps, %d runs, 2 workers ..." % (t1, n // 5))
        t10, v10 = campaign(sbw, d, "ten", n // 5, 10, 2)
        say("  %.1f s; DDS campaign, %d runs of %g s ..." % (t10, args.dds_runs, args.dds_duration))
        tdds, vdds = campaign(sbw, d, "dds", args.dds_runs, 5, 2, base="paper-distributed.yaml",
                              extra=", duration: %g" % args.dds_duration,
                              extra_yaml="transport: dds\ndds: {max_parallel: 2, first_domain: 96}\n")

    print("| measurement | runs | wall [s] | per run [ms] | verdicts |")
    print("|---|---|---|---|---|")
    print("| `sbw campaign`, 2 workers, 5 substeps | %d | %.1f | %.1f | %s |" % (n, t2, 1000 * t2 / n, v2))
    print("| %d sequential `sbw run`, 5 substeps | %d | %.1f | %.1f | - |" % (n, n, tseq, 1000 * tseq / n))
    print("| `sbw campaign`, 1 worker, 5 substeps | %d | %.1f | %.1f | %s |" % (n, t1, 1000 * t1 / n, v1))
    print("| `sbw campaign`, 2 workers, 10 substeps | %d | %.1f | %.1f | %s |" % (n // 5, t10, 1000 * t10 / (n // 5), v10))
    print("| `sbw campaign`, `transport: dds`, %g s runs, 2 at a time | %d | %.1f | %.0f | %s |" % (
        args.dds_duration, args.dds_runs, tdds, 1000 * tdds / args.dds_runs, vdds))
    print()
    print("- campaign (2 workers) vs sequential `sbw run`: %.2fx faster" % (tseq / t2))
    print("- parallel efficiency, 2 workers: T(1) / (2 T(2)) = %.2f" % (t1 / (2 * t2)))
    print("- 5 vs 10 substeps, per run: %.2f" % ((t2 / n) / (t10 / (n // 5))))
    print("- DDS campaign: %.1f runs per minute (%g s simulated each, %.2f simulated s per wall s)" % (
        60 * args.dds_runs / tdds, args.dds_duration, args.dds_runs * args.dds_duration / tdds))


if __name__ == "__main__":
    main()
