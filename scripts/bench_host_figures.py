#!/usr/bin/python3
"""The figures the host moves, measured: what the tests no longer assert.

The tests check what the code guarantees (docs/testing.md); the CPU shares,
wake-up counts, latencies and detection times below depend on the machine's
load and its hypervisor, so they are measured here, several times, and
reported with their spread (median, min-max), in one invocation:

  cpu_share      a 12 s real-time launch of paper-hil.yaml (Cyclone DDS): the
                 host's busy CPU-seconds (summary host_cpu x span) over the CPU
                 its processes took - the ratio a test once held at >= 0.7;
                 the loop thread's re-arms and idle wake-ups per 1000 steps
  offset         the recorder's input age p50 without and with a 600 us
                 release offset (realtime.offset_us), 5 s each, side by side
  far_behind     of the 98 steps a sensor runs after two 50 ms steps, how many
                 it measured from their own state (the 1 ms late-delivery wait)
  kill           seconds from SIGKILL of the controller of a lockstep
                 7-process launch until the launcher ended
  probe          the wake-up probe's wake-ups per CPU and ms of its span

Results go to docs/benchmarks/host-figures.md (this machine, the date, every
value), and as JSON to --json.

Usage: scripts/bench_host_figures.py [--build build] [--runs 3] [--only cpu_share,offset,...]
       [--json runs/bench_host_figures.json] [--domain 78]
"""
import argparse
import datetime
import json
import os
import platform
import signal
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HIL = os.path.join(ROOT, "deployment", "paper-hil.yaml")
DISTRIBUTED = os.path.join(ROOT, "deployment", "paper-distributed.yaml")


def launch(sbw, deployment, out, domain, sets, extra=(), wait=True):
    cmd = [sbw, "launch", deployment, "--out", out, "--domain-id", str(domain), "--quiet"] + list(extra)
    for s in sets:
        cmd += ["--set", s]
    print("  $", " ".join(cmd), flush=True)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if not wait:
        return proc
    proc.wait()
    return json.load(open(os.path.join(out, "summary.json")))


def spread(values):
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    return "%.3g (%.3g-%.3g, %d runs)" % (statistics.median(values), min(values), max(values), len(values))


def cpu_share(sbw, work, domain, i):
    out = os.path.join(work, "cpu_share%d" % i)
    s = launch(sbw, HIL, out, domain, ["mode=realtime", "dds.implementation=cyclonedds"], ["--duration", "12"])
    cpu = s["host_cpu"]
    busy = cpu["busy_percent"] / 100.0 * cpu["cpus"] * s["kernel_threads"]["over_seconds"]
    own = sum(p["run_cpu_seconds"]["user"] + p["run_cpu_seconds"]["system"] for p in s["processes"])
    rearmed = idle = steps = 0
    for p in s["processes"]:
        r = p.get("loop_resumes")
        if r:
            rearmed += r["loop_thread_rearmed"]
            idle += r["loop_thread_idle_wakeups"]
            steps += p["steps_completed"]
    return {"busy_over_own": busy / own if own > 0 else None,
            "rearmed_per_1000_steps": 1000.0 * rearmed / max(1, steps),
            "idle_wakeups_per_1000_steps": 1000.0 * idle / max(1, steps)}


def offset(sbw, work, domain, i):
    ages = {}
    for name, us in (("plain", 0), ("offset", 600)):
        out = os.path.join(work, "offset_%s%d" % (name, i))
        s = launch(sbw, HIL, out, domain, ["mode=realtime", "dds.implementation=cyclonedds",
                                           "components.recorder.realtime={offset_us: %d}" % us,
                                           "components.metrics.realtime={offset_us: %d}" % us], ["--duration", "5"])
        ages[name] = s["realtime"]["recorder"]["input_age_us"]["p50"]
    return {"input_age_p50_us_plain": ages["plain"], "input_age_p50_us_offset_600": ages["offset"]}


def far_behind(sbw, work, domain, i):
    out = os.path.join(work, "far_behind%d" % i)
    launch(sbw, DISTRIBUTED, out, domain,
           ["mode=realtime", "dds.implementation=cyclonedds", "dds.observers=after_run",
            "components.sensor.realtime.cpus=[0]", "components.sensor.realtime.pause_after_us=0",
            "faults.stalled_sensor={kind: timing.overrun, target: sensor, schedule: {once: {start: 1.5, "
            "duration: 0.002}}, params: {extra: 0.05}}"], ["--duration", "3"])
    import csv
    with open(os.path.join(out, "recording.csv")) as f:
        rows = list(csv.DictReader(f))
    caught = sum(1 for r in rows if 1.5015 <= float(r["t"]) <= 1.5995 and r["y"] == r["delta_f"])
    return {"caught_up_of_98": caught}


def kill(sbw, work, domain, i):
    out = os.path.join(work, "kill%d" % i)
    proc = launch(sbw, DISTRIBUTED, out, domain, [], wait=False)
    csv_path = os.path.join(out, "recording.csv")
    while not (os.path.exists(csv_path) and os.path.getsize(csv_path) > 1500000):
        if proc.poll() is not None:
            return {"detection_s": None}
        time.sleep(0.02)
    pid = subprocess.run(["pgrep", "-f", "process controller --deployment .* --out %s" % out],
                         stdout=subprocess.PIPE, text=True).stdout.split()
    if not pid:
        proc.kill()
        return {"detection_s": None}
    os.kill(int(pid[0]), signal.SIGKILL)
    killed = time.monotonic()
    proc.wait()
    return {"detection_s": time.monotonic() - killed}


def probe(sbw, work, domain, i):
    out = os.path.join(work, "probe%d" % i)
    s = launch(sbw, HIL, out, domain, ["mode=realtime", "dds.implementation=cyclonedds"],
               ["--duration", "4", "--wakeup-probe"])
    w = s["wakeup_probe"]
    cpus = len(w["per_cpu"])
    return {"wakeups_per_cpu_and_ms": w["wakeups"] / max(1, cpus * w["periods"]),
            "late_share": w["later_than_500us"] / max(1, w["wakeups"])}


SECTIONS = {"cpu_share": cpu_share, "offset": offset, "far_behind": far_behind, "kill": kill, "probe": probe}


def write_log(path, results, runs):
    today = datetime.date.today().isoformat()
    lines = ["# Figures the host moves (scripts/bench_host_figures.py)", "",
             "Written by the script; each invocation adds a section. Median (min-max) over the runs.", ""]
    if os.path.exists(path):
        old = open(path).read().split("\n## ", 1)
        if len(old) == 2:
            lines = old[0].rstrip("\n").split("\n") + [""]
            previous = "## " + old[1]
        else:
            previous = ""
    else:
        previous = ""
    lines += ["## %s, %s (%s), %d runs each" % (today, platform.node(), platform.machine(), runs), ""]
    lines += ["| section | figure | median (min-max) |", "|---|---|---|"]
    for section, figures in results.items():
        for name, values in figures.items():
            lines.append("| %s | %s | %s |" % (section, name, spread(values)))
    lines.append("")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write("\n".join(lines) + ("\n" + previous if previous else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--only", default=",".join(SECTIONS))
    ap.add_argument("--domain", type=int, default=78)
    ap.add_argument("--json", default=os.path.join(ROOT, "runs", "bench_host_figures.json"))
    ap.add_argument("--log", default=os.path.join(ROOT, "docs", "benchmarks", "host-figures.md"))
    args = ap.parse_args()
    sbw = os.path.join(args.build, "sbw")
    if not os.access(sbw, os.X_OK):
        sys.exit("bench_host_figures: no %s (build first: scripts/build.sh)" % sbw)
    wanted = [s.strip() for s in args.only.split(",") if s.strip()]
    for s in wanted:
        if s not in SECTIONS:
            sys.exit("bench_host_figures: unknown section '%s' (known: %s)" % (s, ", ".join(SECTIONS)))
    results = {}
    with tempfile.TemporaryDirectory(prefix="sbw_host_figures_") as work:
        for section in wanted:
            print("%s:" % section, flush=True)
            figures = {}
            for i in range(args.runs):
                for name, value in SECTIONS[section](sbw, work, args.domain, i).items():
                    figures.setdefault(name, []).append(value)
            results[section] = figures
            for name, values in figures.items():
                print("  %s: %s" % (name, spread(values)), flush=True)
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    json.dump(results, open(args.json, "w"), indent=2)
    write_log(args.log, results, args.runs)
    print("written: %s, %s" % (args.json, args.log))


if __name__ == "__main__":
    main()
