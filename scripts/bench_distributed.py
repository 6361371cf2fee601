#!/usr/bin/env python3
"""Benchmarks of distributed runs, measured side by side in one invocation.

1. DDS ping-pong between two processes (deployment/pingpong-dds.yaml): one
   lockstep step = one round trip = 2 hops, so one-way latency = step / 2.
2. The paper scenario in lockstep, one process per component
   (deployment/paper-distributed.yaml): per-step time, compared with the
   bound "sequential hops per step x one-way latency" (5 hops: plant ->
   sensor -> observer -> controller -> fault_injector -> plant).
3. Launch to step 0 of the full deployment (slowest process).
4. A real-time run at 1 kHz (default 60 s): deadline-miss rate of the plant
   and end-to-end latency sensor sample -> applied torque (p50/p99); again
   with real-time scheduling from the deployment (SCHED_FIFO priorities
   descending along the chain plant > sensor > observer > controller >
   fault_injector, memory locked; the loop threads only).
0. First, the machine's own limit: cyclictest (Debian rt-tests) at 1 kHz,
   2 threads, with and without SCHED_FIFO: p99 and max wake-up latency, so
   the loop's figures can be told from the machine's noise.

Usage: scripts/bench_distributed.py [--build build] [--realtime-seconds 60]
       [--lockstep-seconds 10] [--json runs/bench_distributed.json]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HOPS_PER_STEP = 5


def launch(sbw, deployment, out, domain, duration=None, sets=(), must_complete=True):
    """sbw launch; `sets` are --set overrides ("path=value")."""
    cmd = [sbw, "launch", deployment, "--out", out, "--domain-id", str(domain), "--quiet"]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    for s in sets:
        cmd += ["--set", s]
    print("  $", " ".join(cmd), flush=True)
    result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    summary = json.load(open(os.path.join(out, "summary.json")))
    if result.returncode != 0 and must_complete:
        print(result.stdout)
        sys.exit("benchmark run failed: %s" % summary.get("message"))
    return summary


def cyclictest(seconds, fifo):
    """Wake-up latency at 1 kHz (2 threads): p99 and max in us, from cyclictest's histogram."""
    cmd = ["cyclictest", "-q", "-m", "-t2", "-i1000", "-D%d" % seconds, "-h2000"]
    cmd += ["-p80"] if fifo else ["-p0"]
    print("  $", " ".join(cmd), flush=True)
    try:
        out = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        return {"error": str(e)}
    counts = {}  # latency us -> samples, over both threads
    maxima = []
    for line in out.splitlines():
        if line.startswith("# Max Latencies:"):
            maxima = [int(x) for x in line.split(":")[1].split()]
        elif line and line[0].isdigit():
            fields = line.split()
            counts[int(fields[0])] = counts.get(int(fields[0]), 0) + sum(int(x) for x in fields[1:])
    total = sum(counts.values())
    acc, p99 = 0, None
    for us in sorted(counts):
        acc += counts[us]
        if p99 is None and acc >= 0.99 * total:
            p99 = us
    overflow = total == 0 or p99 is None
    return {"p99_us": p99, "max_us": max(maxima) if maxima else None, "samples": total,
            "note": "beyond the 2 ms histogram" if overflow else ""}


def run_seconds(summary):
    """Time from step 0 to the last step: the slowest process."""
    return max(p["run_seconds"] for p in summary["processes"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--lockstep-seconds", type=float, default=10.0)
    ap.add_argument("--realtime-seconds", type=float, default=60.0)
    ap.add_argument("--cyclictest-seconds", type=int, default=20)
    ap.add_argument("--json", default=os.path.join(ROOT, "runs", "bench_distributed.json"))
    args = ap.parse_args()
    sbw = os.path.join(args.build, "sbw")
    work = tempfile.mkdtemp(prefix="sbw_bench_")
    results = {}

    print("0/4 the machine: cyclictest at 1 kHz, %d s, without and with SCHED_FIFO" % args.cyclictest_seconds)
    results["cyclictest"] = {"other": cyclictest(args.cyclictest_seconds, False),
                             "fifo": cyclictest(args.cyclictest_seconds, True)}

    print("1/4 DDS ping-pong (2 processes)")
    pp = launch(sbw, os.path.join(ROOT, "deployment", "pingpong-dds.yaml"), os.path.join(work, "pingpong"), 91)
    pp_step_us = run_seconds(pp) / pp["steps_completed"] * 1e6
    one_way_us = pp_step_us / 2
    results["pingpong"] = {"steps": pp["steps_completed"], "round_trip_us": pp_step_us, "one_way_us": one_way_us}

    print("2/4 paper scenario, lockstep, 7 processes")
    ls = launch(sbw, os.path.join(ROOT, "deployment", "paper-distributed.yaml"), os.path.join(work, "lockstep"), 92,
                args.lockstep_seconds)
    step_us = run_seconds(ls) / ls["steps_completed"] * 1e6
    bound_us = HOPS_PER_STEP * one_way_us
    results["lockstep"] = {"steps": ls["steps_completed"], "step_us": step_us, "steps_per_second": 1e6 / step_us,
                           "bound_us": bound_us, "fraction_of_bound": bound_us / step_us}

    print("3/4 launch to step 0")
    results["launch_to_step0_seconds"] = ls["launch_to_step0_seconds"]

    print("   the same, grouped in 3 processes (deployment/paper-hil.yaml, 2 hops per step)")
    hil = launch(sbw, os.path.join(ROOT, "deployment", "paper-hil.yaml"), os.path.join(work, "hil"), 94,
                 args.lockstep_seconds)
    hil_step_us = run_seconds(hil) / hil["steps_completed"] * 1e6
    hil_bound_us = 2 * one_way_us
    results["lockstep_3_processes"] = {"step_us": hil_step_us, "steps_per_second": 1e6 / hil_step_us,
                                       "bound_us": hil_bound_us, "fraction_of_bound": hil_bound_us / hil_step_us}

    print("4/4 real-time run at 1 kHz, %.0f s" % args.realtime_seconds)
    rt = launch(sbw, os.path.join(ROOT, "deployment", "paper-distributed.yaml"), os.path.join(work, "realtime"), 93,
                args.realtime_seconds, ["mode=realtime"], must_complete=False)
    plant = rt["realtime"]["plant"]
    print("   the same, 3 processes")
    rt3 = launch(sbw, os.path.join(ROOT, "deployment", "paper-hil.yaml"), os.path.join(work, "realtime3"), 95,
                 args.realtime_seconds, ["mode=realtime"], must_complete=False)
    plant3 = rt3["realtime"]["plant"]
    print("   the same, 7 processes, with real-time scheduling from the deployment")
    chain = [("plant", 50), ("sensor", 49), ("observer", 48), ("controller", 47), ("fault_injector", 46)]
    sched = ["mode=realtime"] + ["components.%s.realtime={priority: %d, lock_memory: true}" % c for c in chain]
    rts = launch(sbw, os.path.join(ROOT, "deployment", "paper-distributed.yaml"), os.path.join(work, "realtime_fifo"),
                 96, args.realtime_seconds, sched, must_complete=False)
    plants = rts["realtime"]["plant"]
    results["realtime_scheduled"] = {
        "plant_steps": plants["steps"], "plant_deadline_misses": plants["deadline_misses"],
        "plant_miss_rate": plants["deadline_misses"] / max(1, plants["steps"]),
        "end_to_end_latency_us": rts.get("end_to_end_latency_us"), "outcome": rts["outcome"],
        "stopped_at_seconds": rts["simulated_seconds"], "message": rts["message"]}
    results["realtime_3_processes"] = {
        "plant_steps": plant3["steps"], "plant_deadline_misses": plant3["deadline_misses"],
        "plant_miss_rate": plant3["deadline_misses"] / max(1, plant3["steps"]),
        "end_to_end_latency_us": rt3.get("end_to_end_latency_us"), "outcome": rt3["outcome"],
        "stopped_at_seconds": rt3["simulated_seconds"], "message": rt3["message"]}
    results["realtime"] = {
        "seconds": args.realtime_seconds,
        "plant_steps": plant["steps"],
        "plant_deadline_misses": plant["deadline_misses"],
        "plant_miss_rate": plant["deadline_misses"] / max(1, plant["steps"]),
        "end_to_end_latency_us": rt.get("end_to_end_latency_us"),
        "outcome": rt["outcome"],
        "stopped_at_seconds": rt["simulated_seconds"],
        "message": rt["message"],
        "per_component": rt["realtime"],
    }

    r = results
    print()
    print("| measurement | value |")
    print("|---|---|")
    for name, label in (("other", "SCHED_OTHER"), ("fifo", "SCHED_FIFO 80")):
        c = r["cyclictest"][name]
        if "error" in c:
            print("| machine: cyclictest 1 kHz, %s | not run: %s |" % (label, c["error"]))
        else:
            print("| machine: cyclictest 1 kHz, %s, 2 threads | wake-up p99 %s us, max %s us %s |" % (
                label, c["p99_us"], c["max_us"], c["note"]))
    print("| DDS ping-pong round trip (2 processes) | %.0f us (one way %.0f us) |" % (pp_step_us, one_way_us))
    print("| lockstep step, 7 processes | %.0f us (%.0f steps/s) |" % (step_us, 1e6 / step_us))
    print("| bound: %d hops x one way | %.0f us |" % (HOPS_PER_STEP, bound_us))
    print("| lockstep step / bound | %.0f %% of the bound (target >= 70 %%) |" % (100 * r["lockstep"]["fraction_of_bound"]))
    print("| launch to step 0 | %.3f s (target < 2 s) |" % r["launch_to_step0_seconds"])
    lat = r["realtime"]["end_to_end_latency_us"] or {}
    print("| real-time 1 kHz, %.0f s: plant deadline misses | %d of %d = %.2f %% (target < 0.1 %%) |" % (
        args.realtime_seconds, plant["deadline_misses"], plant["steps"], 100 * r["realtime"]["plant_miss_rate"]))
    print("| real-time end-to-end latency sensor -> torque | p50 %.0f us, p99 %.0f us (%d steps in time) |" % (
        lat.get("p50", 0), lat.get("p99", 0), lat.get("count", 0)))
    print("| real-time run outcome | %s after %.3f s simulated %s |" % (
        rt["outcome"], rt["simulated_seconds"], ("(" + rt["message"][:100] + ")") if rt["message"] else ""))
    h = r["lockstep_3_processes"]
    print("| lockstep step, 3 processes | %.0f us (%.0f steps/s); %.0f %% of its bound (2 hops x one way = %.0f us) |" % (
        h["step_us"], h["steps_per_second"], 100 * h["fraction_of_bound"], h["bound_us"]))
    r3 = r["realtime_3_processes"]
    lat3 = r3["end_to_end_latency_us"] or {}
    print("| real-time 1 kHz, %.0f s, 3 processes: plant deadline misses | %d of %d = %.2f %%; %s after %.3f s |" % (
        args.realtime_seconds, r3["plant_deadline_misses"], r3["plant_steps"], 100 * r3["plant_miss_rate"],
        r3["outcome"], r3["stopped_at_seconds"]))
    print("| real-time latency, 3 processes | p50 %.0f us, p99 %.0f us |" % (lat3.get("p50", 0), lat3.get("p99", 0)))
    rs = r["realtime_scheduled"]
    print("| real-time 1 kHz, 7 processes, FIFO along the chain: plant deadline misses | %d of %d = %.2f %%; %s after %.3f s |" % (
        rs["plant_deadline_misses"], rs["plant_steps"], 100 * rs["plant_miss_rate"], rs["outcome"],
        rs["stopped_at_seconds"]))
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump(results, f, indent=2)
    print("\nresults: %s" % args.json)


if __name__ == "__main__":
    main()
