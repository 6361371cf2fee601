#!/usr/bin/python3
"""What held the CPUs when a real-time launch missed: runs, traces, attributes.

    scripts/bench_miss_causes.py [--deployment deployment/paper-distributed.yaml]
        [--seconds 20] [--set P=V ...] [--fifo-chain] [--kdamond-off] [--domain 70]
        [--out runs/miss_causes] [--hold-us 300]

One real-time launch (`sbw launch --wakeup-probe`, Cyclone DDS, the recorder
after the run unless --set says otherwise) with a system-wide scheduler
trace of the same seconds (`perf record -k CLOCK_MONOTONIC -e
sched:sched_switch -a`, Debian linux-perf; root), then
scripts/attribute_misses.py on it: for each component, how many of its
misses had a late probe wake-up in their window, and how many a CPU held
for more than --hold-us in one piece by a task outside the launch - by
task - each beside its chance (the same share over every period).
--fifo-chain gives the reference and the plant SCHED_FIFO 50 and the chain
sensor -> observer -> controller -> fault injector 49-46 (as
bench_distributed.py's FIFO rows: the controller waits for the reference's
sample of its step, so the reference is on the chain too);
--kdamond-off switches the host's DAMON threads off for the run and on
again after (scripts/kdamond.py). Also prints how long the loop's threads
ran in one piece while each task outside the loop held a CPU, against
otherwise (attribute_misses.loop_pace: a loop slowed, not preempted).
Writes the run to --out/run, the trace's text to --out/perf.txt and the
figures to --out/attribution.json.
"""

import argparse
import contextlib
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from attribute_misses import (attribute, loop_pace, loop_pids, outside_pieces, pace_text,  # noqa: E402
                              read_late_wakeups, read_misses, read_switch_pieces)
from bench_distributed import ROOT  # noqa: E402
from kdamond import KdamondsPaused  # noqa: E402

CHAIN = [("reference", 50), ("plant", 50), ("sensor", 49), ("observer", 48), ("controller", 47),
         ("fault_injector", 46)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--deployment", default=os.path.join(ROOT, "deployment", "paper-distributed.yaml"))
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--set", action="append", default=[], help="a --set override of the launch")
    ap.add_argument("--fifo-chain", action="store_true", help="SCHED_FIFO 50-46 along the chain, the reference at 50")
    ap.add_argument("--kdamond-off", action="store_true", help="DAMON's kdamonds off for the run (root)")
    ap.add_argument("--domain", type=int, default=70, help="never one the tests use (they take 10-59)")
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "miss_causes"))
    ap.add_argument("--hold-us", type=float, default=300.0)
    args = ap.parse_args()
    if shutil.which("perf") is None:
        sys.exit("perf not found: install Debian's linux-perf (scripts/setup.sh does)")
    if os.geteuid() != 0:
        sys.exit("a system-wide scheduler trace needs root")
    run = os.path.join(args.out, "run")
    shutil.rmtree(run, ignore_errors=True)
    os.makedirs(args.out, exist_ok=True)
    sets = ["mode=realtime", "dds.implementation=cyclonedds", "dds.observers=after_run"] + args.set
    if args.fifo_chain:
        sets += [s for c, p in CHAIN for s in ("components.%s.realtime.priority=%d" % (c, p),
                                                "components.%s.realtime.lock_memory=true" % c)]
    cmd = [os.path.join(args.build, "sbw"), "launch", args.deployment, "--out", run, "--domain-id", str(args.domain),
           "--duration", str(args.seconds), "--wakeup-probe", "--quiet"] + [a for s in sets for a in ("--set", s)]
    data = os.path.join(args.out, "perf.data")
    print("  $", " ".join(cmd), flush=True)
    with KdamondsPaused() if args.kdamond_off else contextlib.nullcontext():
        # The trace covers the launch from before step 0 to its end (the after-run recorder too).
        perf = subprocess.Popen(["perf", "record", "-q", "-k", "CLOCK_MONOTONIC", "-e", "sched:sched_switch", "-a",
                                 "-o", data, "--"] + cmd)
        if perf.wait() != 0 and not os.path.exists(os.path.join(run, "summary.json")):
            sys.exit("the launch (or perf) failed: exit %d" % perf.returncode)
    text = os.path.join(args.out, "perf.txt")
    with open(text, "w") as f:
        subprocess.run(["perf", "script", "-i", data, "-F", "comm,pid,tid,cpu,time,event,trace"], stdout=f,
                       stderr=subprocess.DEVNULL, check=True)
    os.remove(data)  # hundreds of MB for a minute; the text is what the figures come from
    summary = json.load(open(os.path.join(run, "summary.json")))
    misses, spans = read_misses(run)
    switch, ours = read_switch_pieces(text), loop_pids(run)  # the trace, read once
    result = attribute(misses, spans, read_late_wakeups(run), outside_pieces(switch, ours), args.hold_us)
    result["loop_pace"] = loop_pace(switch, ours, args.hold_us)
    result["outcome"] = summary["outcome"]
    result["simulated_seconds"] = summary["simulated_seconds"]
    result["wakeup_probe"] = summary.get("wakeup_probe")
    result["sets"] = sets
    result["kdamond_off"] = args.kdamond_off
    with open(os.path.join(args.out, "attribution.json"), "w") as f:
        json.dump(result, f, indent=1)
    w = summary.get("wakeup_probe") or {}
    print("%s after %.1f s; the probe: %d of %d periods late on some CPU" % (
        summary["outcome"], summary["simulated_seconds"], w.get("periods_with_a_late_wakeup", 0), w.get("periods", 0)))
    print("held pieces (> %.0f us) outside the loop, by task: %s" % (
        args.hold_us, ", ".join("%s %d" % kv for kv in result["held_pieces_by_task"].items()) or "none"))
    for component, c in result["components"].items():
        print("%-15s %5d misses of %d steps; late probe wake-up in the window %d (chance %.1f %%); "
              "a CPU held outside the loop %d of %d in the trace (chance %.1f %%): %s; either %d (chance %.1f %%)" % (
                  component, c["misses"], c["steps"], c["with_a_late_probe_wakeup"], 100 * c["probe_chance"],
                  c["with_a_cpu_held_outside_the_loop"], c["in_trace"], 100 * c["perf_chance"],
                  ", ".join("%s %d" % kv for kv in c["by_task"].items()) or "-", c["with_either"],
                  100 * c["either_chance"]))
    print(pace_text(result["loop_pace"]))


if __name__ == "__main__":
    main()
