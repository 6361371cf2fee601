#!/usr/bin/python3
"""How long a stop of the whole loop a real-time launch survives.

A host that stops the vCPU the loop's processes run on stops all of them at
once (docs/benchmarks/distributed-experiments.md, "The chain on one CPU"). This benchmark does the
same on purpose: at --at seconds into a real-time launch it sends SIGSTOP
to every process of the loop (the components of `paper-distributed.yaml`
but the recorder's), waits the stall, and sends SIGCONT. Per stall length
and build, interleaved, --repeats runs each; per run: the outcome (held /
diverged, and when), the plant's deadline misses released from the stall
to 300 ms after it (scripts/attribute_misses.py reads the same miss log),
and the steps whose applied torque was zero (the plant's initial value, or
its fail-safe after `stale_limit` steps).

Per run also the pauses (realtime.pause_after_us, which
paper-distributed.yaml sets: the run's releases moved later instead of the
steps run back to back) and how long, summed over the components.

Usage: scripts/bench_loop_stall.py [--stalls-ms 30,50,100] [--repeats 3]
       [--seconds 6] [--at 3] [--build build] [--b-build DIR] [--b-sets "sets"]
       [--deployment deployment/paper-distributed.yaml] [--common "sets"]
       [--domain 79] [--json runs/bench_loop_stall.json]
--b-build DIR runs each stall with DIR/sbw too (before / after two builds);
--b-sets "sets" runs each stall with these --set overrides too (B), e.g.
  "components.plant.realtime.pause_after_us=0;..." to compare without pauses.
--common: --set overrides separated by ';' for every run (default
  "dds.implementation=cyclonedds;dds.observers=after_run").
"""
import argparse
import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WINDOW_AFTER_NS = 300_000_000  # misses released up to 300 ms after the stall are the stall's


def loop_processes(out, components):
    """The pids of the launch's component processes (not the log guards they fork: same command line)."""
    found = {}
    for line in subprocess.run(["ps", "-eo", "pid,ppid,args"], capture_output=True, text=True).stdout.splitlines()[1:]:
        pid, ppid, args = line.split(None, 2)
        parts = args.split()
        if "process" in parts and "--out" in parts and parts[parts.index("--out") + 1] == out:
            found[int(pid)] = (int(ppid), parts[parts.index("process") + 1])
    return [pid for pid, (ppid, name) in found.items() if name in components and ppid not in found]


def status_step(out, process):
    try:
        with open(os.path.join(out, "processes", process + ".status")) as f:
            return json.load(f).get("step", -1)
    except (OSError, ValueError):
        return -1


def one_run(sbw, deployment, out, domain, seconds, at, stall_s, sets, components):
    cmd = [sbw, "launch", deployment, "--out", out, "--domain-id", str(domain), "--quiet", "--duration", str(seconds),
           "--set", "mode=realtime"]
    for s in sets:
        cmd += ["--set", s]
    print("  $", " ".join(cmd), "  (stall %.0f ms at %.1f s)" % (stall_s * 1e3, at), flush=True)
    log = open(out + ".log", "w")
    launcher = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    give_up = time.monotonic() + 60
    while status_step(out, "plant") < at * 1000 and launcher.poll() is None and time.monotonic() < give_up:
        time.sleep(0.01)
    pids = loop_processes(out, components)
    t0 = time.clock_gettime_ns(time.CLOCK_MONOTONIC)
    for pid in pids:
        os.kill(pid, signal.SIGSTOP)
    time.sleep(stall_s)
    t1 = time.clock_gettime_ns(time.CLOCK_MONOTONIC)
    for pid in pids:
        os.kill(pid, signal.SIGCONT)
    launcher.wait()
    summary_path = os.path.join(out, "summary.json")
    if not os.path.exists(summary_path):
        sys.exit("benchmark run failed: %s wrote no summary.json (log: %s.log)" % (out, out))
    summary = json.load(open(summary_path))
    misses = 0
    with open(os.path.join(out, "processes", "plant.misses.csv")) as f:
        for row in csv.DictReader(f):
            if row["kind"] == "deadline_miss" and t0 <= int(row["first_release_ns"]) <= t1 + WINDOW_AFTER_NS:
                misses += int(row["steps"])
    zero_torques = 0
    with open(os.path.join(out, "recording.csv")) as f:
        reader = csv.reader(f)
        header = next(reader)
        it, itau = header.index("t"), header.index("tau_motor")
        zero_torques = sum(1 for row in reader if float(row[it]) > 0.1 and float(row[itau]) == 0.0)
    timing = summary.get("realtime", {}).values()
    return {"stall_ms": (t1 - t0) / 1e6, "processes_stopped": len(pids), "outcome": summary["outcome"],
            "pauses": sum(t.get("pauses", 0) for t in timing), "paused_ms": sum(t.get("paused_ms", 0) for t in timing),
            "verdict": summary.get("verdict"), "stopped_at_seconds": summary["simulated_seconds"],
            "plant_misses_after_stall": misses, "zero_torque_steps": zero_torques}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--stalls-ms", default="30,50,100")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--at", type=float, default=3.0, help="simulated seconds into the run at which the loop stops")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--b-build", default=None)
    ap.add_argument("--b-sets", default=None)
    ap.add_argument("--deployment", default=os.path.join(ROOT, "deployment", "paper-distributed.yaml"))
    ap.add_argument("--common", default="dds.implementation=cyclonedds;dds.observers=after_run")
    ap.add_argument("--components", default="reference,plant,sensor,observer,controller,fault_injector",
                    help="the processes stopped: those of these components")
    ap.add_argument("--domain", type=int, default=79)
    ap.add_argument("--json", default=os.path.join(ROOT, "runs", "bench_loop_stall.json"))
    args = ap.parse_args()
    if args.at >= args.seconds:
        sys.exit("--at must be less than --seconds")
    split = lambda text: [s.strip() for s in (text or "").split(";") if s.strip()]
    sets = split(args.common)
    builds = [("A", os.path.join(args.build, "sbw"), sets)]  # label, sbw, --set overrides
    if args.b_build or args.b_sets:
        builds.append(("B", os.path.join(args.b_build or args.build, "sbw"), sets + split(args.b_sets)))
    for _, sbw, _ in builds:
        if not os.access(sbw, os.X_OK):
            sys.exit("no sbw at %s (build first: bash scripts/build.sh)" % sbw)
    components = set(args.components.split(","))
    stalls = [float(s) for s in args.stalls_ms.split(",")]
    results = []
    work = tempfile.mkdtemp(prefix="bench_loop_stall_")
    n = 0
    for stall in stalls:
        for r in range(args.repeats):
            for label, sbw, run_sets in builds:
                n += 1
                print("[%d/%d] stall %.0f ms, build %s, run %d" % (n, len(stalls) * args.repeats * len(builds), stall,
                                                                   label, r + 1), flush=True)
                out = os.path.join(work, "%s_%g_%d" % (label, stall, r))
                res = one_run(sbw, args.deployment, out, args.domain, args.seconds, args.at, stall / 1e3, run_sets,
                              components)
                res.update({"build": label, "sbw": sbw, "requested_stall_ms": stall})
                print("    %s, %s at %.3f s; plant misses after the stall %d; zero torques %d; %d pauses, %.0f ms; "
                      "%d processes stopped"
                      % (res["outcome"], res["verdict"], res["stopped_at_seconds"], res["plant_misses_after_stall"],
                         res["zero_torque_steps"], res["pauses"], res["paused_ms"], res["processes_stopped"]),
                      flush=True)
                results.append(res)
    print("\n| stall | variant | completed | plant misses after the stall, per run | steps with zero torque | "
          "paused, ms |")
    print("|---|---|---|---|---|---|")
    for stall in stalls:
        for label, _, _ in builds:
            rs = [x for x in results if x["requested_stall_ms"] == stall and x["build"] == label]
            print("| %.0f ms | %s | %d of %d | %s | %s | %s |" % (
                stall, label, sum(1 for x in rs if x["outcome"] == "completed"), len(rs),
                " / ".join(str(x["plant_misses_after_stall"]) for x in rs),
                " / ".join(str(x["zero_torque_steps"]) for x in rs),
                " / ".join("%.0f" % x["paused_ms"] for x in rs)))
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"variants": {label: {"sbw": sbw, "sets": v} for label, sbw, v in builds}, "runs": results}, f,
                  indent=2)
    print("\nresults: %s (run directories under %s)" % (args.json, work))


if __name__ == "__main__":
    main()
