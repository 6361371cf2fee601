#!/usr/bin/python3
"""Which of a real-time run's deadline misses fell where the machine was busy elsewhere.

    scripts/attribute_misses.py RUN_DIR [--component plant] [--perf-script FILE] [--json]

Reads the run's miss log (RUN_DIR/processes/*.misses.csv from `sbw launch`,
RUN_DIR/misses.csv from `sbw run`; format in docs/deployment-format.md) and
matches each miss of a component to what else happened in its window - the
period before its release and the period after (a plant's miss at step k is
a torque of step k-1 that did not come in the period before; a consumer's
at k a sample that did not come in the period after):

- the wake-up probe's late wake-ups (RUN_DIR/wakeup_probe.csv, written by
  `sbw launch --wakeup-probe`): a window counts if one of its threads, on
  any CPU, was due in it or was still late into it;
- with --perf-script: a scheduler trace of the same seconds, the text of

      perf record -k CLOCK_MONOTONIC -e sched:sched_switch -a -- sleep S
      perf script -F comm,pid,tid,cpu,time,event,trace

  (CLOCK_MONOTONIC: the miss log's clock). A window counts for a task
  outside the loop - not one of the launch's processes (their "pid" in
  processes/*.json, "launcher_pid" in summary.json) - that ran on a CPU for
  more than --hold-us of it in one piece.

Each figure comes with its chance: the share of all the run's periods (in
the probe's or the trace's span) whose window has the same - what the
misses would show if they had nothing to do with it. A share of misses far
above its chance names a cause; one near it does not.

With --perf-script it also says how long the loop's own threads ran in one
piece while each such task held another CPU, against their pieces while
none did (`loop_pace`): the same work taking longer means the loop's CPU
was slowed from outside without being taken - on this project's VMs the
host's DAMON thread (kdamond.0) on one vCPU slowed the loop on the other
(docs/benchmarks/distributed-experiments.md, "DAMON's sampling slows the other CPU").
"""

import argparse
import bisect
import csv
import glob
import json
import os
import re
import statistics
import sys
from collections import Counter, defaultdict

PERIOD_NS = 1_000_000


def read_misses(run_dir):
    """{component: [release_ns of each missed step]} (deadline misses), and {component: (from_ns, to_ns)}: its run."""
    files = sorted(glob.glob(os.path.join(run_dir, "processes", "*.misses.csv")))
    if os.path.exists(os.path.join(run_dir, "misses.csv")):
        files.append(os.path.join(run_dir, "misses.csv"))
    if not files:
        sys.exit("%s: no processes/*.misses.csv or misses.csv (only real-time runs write them)" % run_dir)
    misses, spans, shifted = defaultdict(list), {}, defaultdict(int)
    for path in files:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                first, steps = int(row["first_release_ns"]), int(row["steps"])
                if row["kind"] == "steps":
                    spans[row["component"]] = (first, first + steps * PERIOD_NS)
                    misses.setdefault(row["component"], [])
                elif row["kind"] == "deadline_miss":
                    misses[row["component"]].extend(first + i * PERIOD_NS for i in range(steps))
                elif row["kind"] == "release_shift":  # a pause: the run ends that much later
                    shifted[row["component"]] += steps * PERIOD_NS
    spans = {c: (a, b + shifted[c]) for c, (a, b) in spans.items()}
    return {c: sorted(r) for c, r in misses.items()}, spans


def read_late_wakeups(run_dir):
    """[(from_ns, to_ns)]: each late wake-up of the probe, from when it was due to when it woke; None without the file."""
    path = os.path.join(run_dir, "wakeup_probe.csv")
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        return sorted((int(r["scheduled_ns"]), int(r["scheduled_ns"]) + int(float(r["late_us"]) * 1e3))
                      for r in csv.DictReader(f))


def loop_pids(run_dir):
    """The pids of the launch's processes (and its launcher): their threads are the loop's."""
    pids = set()
    for path in glob.glob(os.path.join(run_dir, "processes", "*.json")):
        with open(path) as f:
            pid = json.load(f).get("pid")
        if pid:
            pids.add(int(pid))
    summary = os.path.join(run_dir, "summary.json")
    if os.path.exists(summary):
        with open(summary) as f:
            pid = json.load(f).get("launcher_pid")
        if pid:
            pids.add(int(pid))
    return pids


SWITCH = re.compile(r"^\s*(?P<comm>.+?)\s+(?P<pid>-?\d+)/(?P<tid>-?\d+)\s+\[(?P<cpu>\d+)\]\s+(?P<time>[\d.]+):\s+"
                    r"sched:sched_switch:.*?==> next_comm=(?P<next_comm>.+?) next_pid=(?P<next_tid>\d+)")


def read_switch_pieces(path):
    """[(from_ns, to_ns, tid, comm)]: each piece a task ran on a CPU; {tid: pid}; and the trace's span."""
    tgid = {}  # tid -> pid, from the tasks seen running
    current = {}  # cpu -> (since_ns, tid, comm)
    pieces = []
    first = last = None
    with open(path, errors="replace") as f:
        for line in f:
            m = SWITCH.match(line)
            if not m:
                continue
            t = int(round(float(m.group("time")) * 1e9))
            first = t if first is None else first
            last = t
            tgid[int(m.group("tid"))] = int(m.group("pid"))
            cpu = int(m.group("cpu"))
            if cpu in current:
                since, tid, comm = current[cpu]
                if tid != 0:
                    pieces.append((since, t, tid, comm))
            current[cpu] = (t, int(m.group("next_tid")), m.group("next_comm"))
    if first is None:
        sys.exit("%s: no sched:sched_switch lines (record with -e sched:sched_switch, "
                 "print with -F comm,pid,tid,cpu,time,event,trace)" % path)
    return pieces, tgid, (first, last)


def outside_pieces(switch, ours):
    """From read_switch_pieces: [(from_ns, to_ns, comm)], each piece a task outside the loop (not of the
    pids `ours`) ran on a CPU, sorted; and the trace's span."""
    pieces, tgid, span = switch
    return sorted((a, b, comm) for a, b, tid, comm in pieces if tgid.get(tid, tid) not in ours), span


def loop_pace(switch, ours, hold_us=300.0):
    """How long the loop's own threads ran in one piece while a task outside the loop held another CPU
    (a piece of more than hold_us), by task, against their pieces that overlapped no such hold.

    The loop's threads do the same work each step, so pieces that grow while another CPU is held say
    the loop's CPU was slowed from outside without being taken (on a VM: the host's work for the other
    vCPU). A piece overlaps a hold of length H with a chance that grows with L + H, so a hold of
    300 us or more biases a piece of tens of microseconds by some percent only."""
    pieces, tgid, _ = switch  # read_switch_pieces
    own = sorted((a, b) for a, b, tid, _ in pieces if tgid.get(tid, tid) in ours)
    held = sorted((a, b, comm) for a, b, tid, comm in pieces
                  if tgid.get(tid, tid) not in ours and b - a > hold_us * 1e3)
    starts = [a for a, _, _ in held]
    longest = max((b - a for a, b, _ in held), default=0)
    during, otherwise = defaultdict(list), []
    for a, b in own:
        tasks = {held[i][2] for i in overlaps(held, starts, a, b, longest)}
        for task in tasks:
            during[task].append(b - a)
        if not tasks:
            otherwise.append(b - a)
    result = {task: {"pieces": len(v), "median_us": statistics.median(v) / 1e3} for task, v in during.items()}
    result["otherwise"] = {"pieces": len(otherwise),
                           "median_us": statistics.median(otherwise) / 1e3 if otherwise else 0.0}
    return result


def window(release_ns):
    return release_ns - PERIOD_NS, release_ns + PERIOD_NS


def overlaps(intervals, starts, lo, hi, longest):
    """Indices of the intervals (sorted by start, `starts` their starts) that overlap [lo, hi)."""
    i = bisect.bisect_left(starts, lo - longest)
    out = []
    while i < len(intervals) and intervals[i][0] < hi:
        if intervals[i][1] > lo:
            out.append(i)
        i += 1
    return out


def attribute(misses, spans, late_wakeups=None, perf=None, hold_us=300.0):
    """Per component: its misses, how many of them the probe's late wake-ups and the trace's held CPUs
    explain, and the chance of each: the same share over every period of its run (of the trace's span)."""
    if late_wakeups is not None:
        starts = [a for a, _ in late_wakeups]
        longest = max((b - a for a, b in late_wakeups), default=0)
    if perf is not None:
        pieces, perf_span = perf
        held = [(a, b, comm) for a, b, comm in pieces if b - a > hold_us * 1e3]
        held_starts = [a for a, _, _ in held]
        held_longest = max((b - a for a, b, _ in held), default=0)

    def probe_hit(release):
        lo, hi = window(release)
        return bool(overlaps(late_wakeups, starts, lo, hi, longest))

    def held_by(release):
        lo, hi = window(release)
        return {held[i][2] for i in overlaps(held, held_starts, lo, hi, held_longest)
                if min(held[i][1], hi) - max(held[i][0], lo) > hold_us * 1e3}

    def share(releases, hit):
        return sum(1 for r in releases if hit(r)) / len(releases) if releases else 0.0

    result = {"window": "the period before the release and the period after", "components": {}}
    for component, releases in sorted(misses.items()):
        lo, hi = spans.get(component, (releases[0], releases[-1] + PERIOD_NS) if releases else (0, 0))
        every_period = list(range(lo, hi, PERIOD_NS))
        c = {"steps": len(every_period), "misses": len(releases)}
        if late_wakeups is not None:
            c["with_a_late_probe_wakeup"] = sum(1 for r in releases if probe_hit(r))
            c["probe_chance"] = share(every_period, probe_hit)
        if perf is not None:
            inside = lambda r: perf_span[0] + PERIOD_NS <= r <= perf_span[1] - PERIOD_NS
            in_trace = [r for r in releases if inside(r)]
            by_task = Counter()
            for r in in_trace:
                by_task.update(held_by(r))
            c["in_trace"] = len(in_trace)
            c["with_a_cpu_held_outside_the_loop"] = sum(1 for r in in_trace if held_by(r))
            c["perf_chance"] = share([r for r in every_period if inside(r)], lambda r: bool(held_by(r)))
            c["by_task"] = dict(by_task.most_common())
            if late_wakeups is not None:  # what neither explains is the loop's own, or the host's unseen
                either = lambda r: probe_hit(r) or bool(held_by(r))
                c["with_either"] = sum(1 for r in in_trace if either(r))
                c["either_chance"] = share([r for r in every_period if inside(r)], either)
        result["components"][component] = c
    if perf is not None:
        result["trace_seconds"] = (perf_span[1] - perf_span[0]) * 1e-9
        result["hold_us"] = hold_us
        result["held_pieces_by_task"] = dict(Counter(comm for _, _, comm in held).most_common())
    return result


def percent(n, d):
    return "%.1f %%" % (100.0 * n / d) if d else "-"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("--component", action="append", help="only these components (default: all with misses)")
    ap.add_argument("--perf-script", help="text of `perf script -F comm,pid,tid,cpu,time,event,trace`")
    ap.add_argument("--hold-us", type=float, default=300.0,
                    help="a task outside the loop counts if it ran this long in one piece in the window")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args()
    misses, spans = read_misses(args.run_dir)
    if args.component:
        misses = {c: misses.get(c, []) for c in args.component}
    late = read_late_wakeups(args.run_dir)
    ours = loop_pids(args.run_dir)
    switch = read_switch_pieces(args.perf_script) if args.perf_script else None  # the trace, read once
    perf = outside_pieces(switch, ours) if switch else None
    if late is None and perf is None:
        sys.exit("%s: no wakeup_probe.csv (launch with --wakeup-probe) and no --perf-script: nothing to match" %
                 args.run_dir)
    r = attribute(misses, spans, late, perf, args.hold_us)
    if switch:
        r["loop_pace"] = loop_pace(switch, ours, args.hold_us)
    if args.json:
        print(json.dumps(r, indent=1))
        return
    for component, c in r["components"].items():
        line = "%-15s %6d misses" % (component, c["misses"])
        if "with_a_late_probe_wakeup" in c:
            line += "; a late probe wake-up in the window: %s (chance %s)" % (
                percent(c["with_a_late_probe_wakeup"], c["misses"]), percent(c["probe_chance"], 1))
        if "in_trace" in c:
            line += "; of %d in the trace, a CPU held > %.0f us by a task outside the loop: %s (chance %s) %s" % (
                c["in_trace"], r["hold_us"], percent(c["with_a_cpu_held_outside_the_loop"], c["in_trace"]),
                percent(c["perf_chance"], 1), ", ".join("%s %d" % kv for kv in c["by_task"].items()))
        if "with_either" in c:
            line += "; either: %s (chance %s)" % (percent(c["with_either"], c["in_trace"]), percent(c["either_chance"], 1))
        print(line)
    if "loop_pace" in r:
        print(pace_text(r["loop_pace"]))


def pace_text(pace):
    """One line: the loop's median piece while each task outside it held a CPU, and otherwise."""
    def one(task, p):
        what = "otherwise" if task == "otherwise" else "while %s held a CPU" % task
        return "%.0f us %s (%d pieces)" % (p["median_us"], what, p["pieces"])
    by_pieces = sorted(pace.items(), key=lambda kv: -kv[1]["pieces"])
    return "the loop's threads ran in pieces of (median): " + "; ".join(one(task, p) for task, p in by_pieces)


if __name__ == "__main__":
    main()
