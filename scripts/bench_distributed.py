#!/usr/bin/python3
"""Benchmarks of distributed runs, measured side by side in one invocation.

Sections 1-4 run once per variant (VARIANTS: Fast DDS, Cyclone DDS -
dds.implementation -, Cyclone DDS with dds.step_on_receive off, and Cyclone
DDS with dds.observers: after_run - the recorder's process off the network,
run on the others' logs after the run -, and that again with the plant's
realtime.cpu_dma_latency_us: 0, which keeps the host's idle CPUs polling
while it runs), side by side in one table.

1. DDS ping-pong between two processes (deployment/pingpong-dds.yaml): one
   lockstep step = one round trip = 2 hops, so one-way latency = step / 2;
   next to a pipe round trip between two processes measured in the same run
   (tests/bench/pipe_pingpong.cc), the machine's floor.
2. The paper scenario in lockstep, one process per component
   (deployment/paper-distributed.yaml): per-step time, compared with the
   bound "sequential hops per step x one-way latency" (5 hops: plant ->
   sensor -> observer -> controller -> fault_injector -> plant), and with a
   second floor: the CPU a step costs (every process's user + system time)
   over the machine's CPUs.
3. Launch to step 0 of the full deployment (slowest process).
4. A real-time run at 1 kHz (default 60 s): deadline-miss rate of the plant,
   end-to-end latency sensor sample -> applied torque (p50/p99), and the
   share of torques applied a period or more late (what precedes a
   divergence; over the run and its last 100 steps); again
   with real-time scheduling from the deployment (SCHED_FIFO priorities
   descending along the chain reference = plant > sensor > observer >
   controller > fault_injector, memory locked; the threads that run steps).
   Each real-time launch measures the machine's own wake-ups beside it
   (sbw launch --wakeup-probe: a launcher thread per CPU at 1 kHz and
   SCHED_FIFO 99, like cyclictest in the same seconds, which the loop's own
   threads cannot delay; --no-wakeup-probe leaves it out): the share of
   periods in which some CPU's thread woke late, the misses split by the
   seconds in which it woke late or not, and the plant's misses with a late
   wake-up in their window against that share's chance
   (scripts/attribute_misses.py; scripts/bench_miss_causes.py adds a
   scheduler trace).
   Every run also reports the share of this host's CPU time its hypervisor
   stole while it ran (summary.json "host_cpu"): a vCPU that is not running
   misses its deadlines whatever the loop does. And the writes that blocked
   until readers acknowledged (Cyclone DDS counts them: writes_throttled),
   and the CPU the kernel's own threads took (summary.json kernel_threads:
   a kernel thread on a kernel without preemption holds its CPU against
   every user thread, SCHED_FIFO ones too).
0. First, the machine's own limit: cyclictest (Debian rt-tests) at 1 kHz,
   2 threads, with and without SCHED_FIFO: p99 and max wake-up latency, so
   the loop's figures can be told from the machine's noise - under the
   host's own idle policy (--laptop), as the loop runs, and once with idle
   CPUs polling (cyclictest's default; a pipe round trip too), the machine
   the last variant asks for; again without
   SCHED_FIFO at the end, since a shared host's noise changes within an
   invocation. And floors of the loops' own shapes: a chain of 5 processes
   (the seven-process loop's hops) and one of 2 (paper-hil.yaml's: rig ->
   ecu -> rig) passing a byte over pipes, released at 1 kHz
   (tests/bench/pipe_chain.cc), whose periods missed (the byte not back by
   the next release) are what a chain of wake-ups costs on this machine
   without any middleware.

Usage: scripts/bench_distributed.py [--build build] [--realtime-seconds 60]
       [--lockstep-seconds 10] [--cyclictest-seconds 20] [--no-fifo] [--no-wakeup-probe]
       [--variants "cyclonedds;cyclonedds, observers after run"] [--kdamond-off]
       [--json runs/bench_distributed.json]
--kdamond-off switches the host's DAMON threads off for the whole invocation
(machine rows and loop rows alike) and on again at its end (scripts/kdamond.py;
root). On this project's VMs DAMON samples physical memory every 500 ms and,
while it runs on one vCPU, the loop's threads on the other ran 4.5x slower
without being preempted - cyclictest does not see it (docs/benchmarks/distributed-experiments.md,
"DAMON's sampling slows the other CPU"). An explicit option, never a default.
"""
import argparse
import contextlib
import csv
import glob
import json
import os
import resource
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from attribute_misses import attribute, read_late_wakeups, read_misses  # noqa: E402
from kdamond import KdamondsPaused, kdamond_states  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HOPS_PER_STEP = 5


def launch(sbw, deployment, out, domain, duration=None, sets=(), must_complete=True, preexec_fn=None, probe=False):
    """sbw launch; `sets` are --set overrides ("path=value"); preexec_fn e.g. CpuLimit.enter (cpu_limit.py).

    Returns the run's summary.json, with "cpu_seconds" added: the user + system
    CPU of the launcher and every process it waited for (getrusage of children)."""
    cmd = [sbw, "launch", deployment, "--out", out, "--domain-id", str(domain), "--quiet"]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    for s in sets:
        cmd += ["--set", s]
    if probe:  # the machine's own wake-ups in the same seconds (host/wakeup_probe.h)
        cmd += ["--wakeup-probe"]
    print("  $", " ".join(cmd), flush=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, preexec_fn=preexec_fn)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if not os.path.exists(os.path.join(out, "summary.json")):  # refused before it ran (a wrong --set, say)
        print(result.stdout)
        sys.exit("benchmark run failed: %s wrote no summary.json" % out)
    summary = json.load(open(os.path.join(out, "summary.json")))
    summary["cpu_seconds"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if result.returncode != 0 and must_complete:
        print(result.stdout)
        sys.exit("benchmark run failed: %s" % summary.get("message"))
    return summary


def cyclictest_histogram(out):
    """cyclictest's -h output, over all its threads: {latency us: samples}, the samples beyond the
    histogram, and each thread's maximum."""
    counts, overflows, maxima = {}, 0, []
    for line in out.splitlines():
        if line.startswith("# Max Latencies:"):
            maxima = [int(x) for x in line.split(":")[1].split()]
        elif line.startswith("# Histogram Overflows:"):
            overflows = sum(int(x) for x in line.split(":")[1].split())
        elif line and line[0].isdigit():
            fields = line.split()
            counts[int(fields[0])] = counts.get(int(fields[0]), 0) + sum(int(x) for x in fields[1:])
    return counts, overflows, maxima


def later_share(counts, overflows, us):
    """The share of a cyclictest_histogram's samples later than `us` (those beyond it among them)."""
    total = sum(counts.values()) + overflows
    return (sum(n for v, n in counts.items() if v > us) + overflows) / max(1, total)


def cyclictest(seconds, fifo, idle_polls=False):
    """Wake-up latency at 1 kHz (2 threads): p99 and max in us, from cyclictest's histogram.

    cyclictest by default holds /dev/cpu_dma_latency at 0 while it runs (an idle CPU polls instead of
    halting, where the cpuidle driver honours the request); --laptop leaves the host's idle policy, the
    one the loop runs under unless its deployment asks (realtime.cpu_dma_latency_us). idle_polls: the
    default, for the row beside the loop's variant that asks."""
    cmd = ["cyclictest", "-q", "-m", "-t2", "-i1000", "-D%d" % seconds, "-h2000"]
    cmd += ["-p80"] if fifo else ["-p0"]
    if not idle_polls:
        cmd += ["--laptop"]
    print("  $", " ".join(cmd), flush=True)
    try:
        out = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        return {"error": str(e)}
    counts, overflows, maxima = cyclictest_histogram(out)
    total = sum(counts.values()) + overflows
    later = lambda us: later_share(counts, overflows, us)
    acc, p99 = 0, None
    for us in sorted(counts):
        acc += counts[us]
        if p99 is None and acc >= 0.99 * total:
            p99 = us
    overflow = total == 0 or p99 is None
    return {"p99_us": p99, "max_us": max(maxima) if maxima else None, "samples": total,
            "later_than_500us": later(500), "later_than_1ms": later(1000),
            "note": "beyond the 2 ms histogram" if overflow else ""}


def ddsperf_round_trip(seconds):
    """Cyclone DDS's own ping-pong (ddsperf, cyclonedds-tools): the middleware alone, answering from its receive
    thread. The p50 of the last one-second report, in us."""
    config = ('<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
              '<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>'
              '<Peers><Peer address="127.0.0.1"/></Peers>'
              '</Discovery></Domain></CycloneDDS>')
    env = dict(os.environ, CYCLONEDDS_URI=config)
    try:
        pong = subprocess.Popen(["ddsperf", "-i", "97", "pong"], env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        out = subprocess.run(["ddsperf", "-i", "97", "-D", str(seconds), "ping"], env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, timeout=seconds + 20).stdout
        pong.terminate()
        pong.wait()
    except (OSError, subprocess.SubprocessError) as e:
        return {"error": str(e)}
    reports = [l for l in out.splitlines() if " 50% " in l and " mean " in l]
    if not reports:
        return {"error": "no ddsperf report"}
    fields = reports[-1].split()
    value = lambda key: float(fields[fields.index(key) + 1].rstrip("us"))
    return {"p50_us": value("50%"), "mean_us": value("mean"), "p99_us": value("99%")}


def host_steal_percent(summary):
    """The share of this host's CPU time its hypervisor took while the run's processes ran (summary.json
    "host_cpu", host/host_cpu.h): a real-time deadline can be missed because the vCPU was not running at all.
    None where the launcher could not read /proc/stat."""
    return (summary.get("host_cpu") or {}).get("steal_percent")


STOLEN = 2.0  # percent: a second in which the hypervisor took more than this of the CPU time is "stolen"
KERNEL_BUSY_MS = 3.0  # a second in which the kernel's own threads ran more than this (ms) is "kernel-busy"


def misses_split(out, summary, column, threshold):
    """From a real-time launch's host_cpu.csv (host/host_cpu_timeline.h): the deadline misses (every
    component's) in the seconds whose `column` is above `threshold`, and in the others - up to the
    second after the run's last step (a diverged run's survivors go on missing deadlines on held
    inputs until the end; those seconds say nothing). The misses come from status files up to a
    second old, so a miss can land in the second after its own. None without the file or column."""
    path = os.path.join(out, "host_cpu.csv")
    if not os.path.exists(path):
        return None
    last = summary.get("launch_to_step0_seconds", 0) + summary["simulated_seconds"] + 1.0
    with open(path) as f:
        reader = csv.DictReader(f)
        if column not in (reader.fieldnames or []):
            return None
        rows = [(float(r["seconds"]), float(r[column]), int(r["deadline_misses"])) for r in reader]
    w = {"seconds": 0, "seconds_above": 0, "misses": 0, "misses_in_seconds_above": 0}
    before = 0
    for t, value, so_far in rows:
        new, before = so_far - before, so_far
        if t > last:
            break
        w["seconds"] += 1
        w["misses"] += new
        if value > threshold:
            w["seconds_above"] += 1
            w["misses_in_seconds_above"] += new
    return w


def misses_where_stolen(out, summary):
    """The misses in the seconds with more than STOLEN % of the CPU time stolen, and in the others."""
    return misses_split(out, summary, "steal_percent", STOLEN)


def misses_where_kernel_busy(out, summary):
    """The misses in the seconds in which the kernel's threads ran more than KERNEL_BUSY_MS, and in
    the others."""
    return misses_split(out, summary, "kernel_threads_ms", KERNEL_BUSY_MS)


def misses_where_machine_late(out, summary):
    """The misses in the seconds in which the launcher's wakeup probe woke later than 500 us at least
    once (the machine itself was late then), and in the others."""
    return misses_split(out, summary, "probe_late_wakeups", 0)


def wakeup_probe(summary):
    """The launch's wakeup probe: its share of wake-ups later than 500 us, and the latest (us)."""
    w = summary.get("wakeup_probe")
    if not w:
        return None
    return {"policy": w.get("policy"), "wakeups": w["wakeups"],
            "later_than_500us": w["later_than_500us"] / max(1, w["wakeups"]), "max_us": w["max_late_us"],
            "cpus": len(w.get("per_cpu", [])),
            "periods_late_on_some_cpu": w.get("periods_with_a_late_wakeup", 0) / max(1, w.get("periods", 0))}


def plant_misses_matched(out, intervals):
    """The plant's misses with one of `intervals` [(from_ns, to_ns)] in their window, and that share's
    chance (scripts/attribute_misses.py); None without the intervals or the miss log."""
    if intervals is None or not glob.glob(os.path.join(out, "processes", "*.misses.csv")):
        return None
    misses, spans = read_misses(out)
    plant = attribute({"plant": misses.get("plant", [])}, spans, intervals)["components"]["plant"]
    # attribute() takes the intervals as the probe's late wake-ups, whatever they are here
    return {"misses": plant["misses"], "in_window": plant["with_a_late_probe_wakeup"], "chance": plant["probe_chance"]}


def plant_misses_on_late_wakeups(out):
    """The plant's misses with a late probe wake-up in their window; None without the probe's file."""
    return plant_misses_matched(out, read_late_wakeups(out))


def timeline_ticks(out):
    """[(tick_ns, tick_ns + 1 ms)]: when the launcher did its once-a-second host-timeline work
    (host_cpu.csv's tick_ns, the miss log's clock); None without the column."""
    path = os.path.join(out, "host_cpu.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        reader = csv.DictReader(f)
        if "tick_ns" not in (reader.fieldnames or []):
            return None
        return sorted((int(r["tick_ns"]), int(r["tick_ns"]) + 1_000_000) for r in reader)


def plant_misses_on_timeline_ticks(out):
    """The plant's misses with the launcher's timeline work in their window (one run of 2026-12-23 had
    36 of its 74 there: docs/benchmarks/distributed-experiments.md, "DAMON's sampling slows the other CPU")."""
    return plant_misses_matched(out, timeline_ticks(out))


def run_seconds(summary):
    """Time from step 0 to the last step: the slowest process on the network."""
    return max(p["run_seconds"] for p in summary["processes"] if not p.get("after_run"))


def run_cpu_seconds(summary):
    """User + system CPU of the processes on the network over their steps (each process's
    run_cpu_seconds); the launcher's, the start-up's and an after-run recorder's are not in it."""
    return sum(p["run_cpu_seconds"]["user"] + p["run_cpu_seconds"]["system"]
               for p in summary["processes"] if not p.get("after_run"))


def writes_throttled(summary):
    """Writes that blocked until readers acknowledged, over the processes that count them (Cyclone
    DDS: processes/NAME.json writes_throttled), and the seconds they blocked; None if none counts."""
    counted = [p["writes_throttled"] for p in summary["processes"] if "writes_throttled" in p]
    if not counted:
        return None
    return {"writes": sum(w["writes"] for w in counted), "seconds": sum(w["seconds"] for w in counted)}


def kernel_threads(summary):
    """The kernel's own threads' CPU over the run (summary.json kernel_threads, host/kernel_threads.h):
    milliseconds per second, and the thread that ran most; None if not reported."""
    k = summary.get("kernel_threads")
    if not k or not k.get("over_seconds"):
        return None
    top = k["top"][0] if k["top"] else {"name": "-", "seconds": 0}
    return {"ms_per_second": 1e3 * k["seconds"] / k["over_seconds"], "top": top["name"],
            "top_ms_per_second": 1e3 * top["seconds"] / k["over_seconds"]}


def after_run_seconds(summary):
    """dds.observers: after_run: the wall time of the processes run on the logs, after the run."""
    return sum(p["wall_seconds"] for p in summary["processes"] if p.get("after_run"))


class IdleCpusPoll:
    """A PM QoS request of 0 us on /dev/cpu_dma_latency, held inside the `with` (what
    realtime.cpu_dma_latency_us: 0 asks for a run; root). Whether it changes anything is the cpuidle
    driver's: haltpoll honours it, no driver ("none": the idle loop halts) does not."""

    def __enter__(self):
        self.fd = os.open("/dev/cpu_dma_latency", os.O_WRONLY)
        os.write(self.fd, struct.pack("i", 0))
        return self

    def __exit__(self, *exc):
        os.close(self.fd)


def cpuidle():
    """The kernel's cpuidle driver and governor ("none" without a driver)."""
    read = lambda name: open("/sys/devices/system/cpu/cpuidle/" + name).read().strip() \
        if os.path.exists("/sys/devices/system/cpu/cpuidle/" + name) else "none"
    return {"driver": read("current_driver"), "governor": read("current_governor")}


def pipe_round_trip(build, idle_polls=False):
    """The machine's floor: a pipe round trip between two processes (tests/bench/pipe_pingpong.cc);
    idle_polls: with IdleCpusPoll held."""
    cmd = [os.path.join(build, "bench_pipe_pingpong"), "20000"]
    if not idle_polls:
        return json.loads(subprocess.run(cmd, stdout=subprocess.PIPE, text=True, check=True).stdout)
    try:
        with IdleCpusPoll():
            return json.loads(subprocess.run(cmd, stdout=subprocess.PIPE, text=True, check=True).stdout)
    except OSError as e:
        return {"error": str(e)}


def pipe_chain(build, seconds, hops=5):
    """The machine's floor for a chain: a byte through a ring of `hops` processes over pipes, released
    at 1 kHz like the loop (tests/bench/pipe_chain.cc); a period whose byte is not back by the next
    release is a miss. cyclictest wakes one thread by its own CPU's timer; a chain wakes other
    processes, often on the other CPU."""
    out = subprocess.run([os.path.join(build, "bench_pipe_chain"), str(int(seconds * 1000)), str(hops)],
                         stdout=subprocess.PIPE, text=True, check=True).stdout
    return json.loads(out)


def late_torques(out, steps):
    """What precedes a real-time divergence (docs/benchmarks/distributed-experiments.md): the share of steps whose applied
    torque (tau_motor of step k) is not the fault injector's u of step k-1 - a torque applied one or
    more periods late - over the run and over its last 100 steps. With dds.observers: after_run (every
    producer's own samples) a lower bound: a late torque equal to the one before it (the fault
    injector held a late command, so its u of k-1 repeats its u of k-2) reads as on time; the
    plant's deadline_misses is the exact count (docs/benchmarks/distributed-experiments.md, "The loop thread's wake-up at
    each release"). A live recorder's rows can be its own missed samples too. None without a CSV
    recording."""
    path = os.path.join(out, "recording.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        reader = csv.reader(f)
        header = next(reader)
        iu, itau = header.index("u"), header.index("tau_motor")
        rows = [(row[iu], row[itau]) for row in reader]
    n = min(steps, len(rows))
    late = [rows[k][1] != rows[k - 1][0] for k in range(1, n)]  # the same double prints the same text
    tail = late[-100:]
    return {"share": sum(late) / max(1, len(late)), "share_last_100_steps": sum(tail) / max(1, len(tail))}


def plant_realtime(summary, out):
    plant = summary["realtime"]["plant"]
    return {"plant_steps": plant["steps"], "plant_deadline_misses": plant["deadline_misses"],
            "plant_miss_rate": plant["deadline_misses"] / max(1, plant["steps"]),
            "end_to_end_latency_us": summary.get("end_to_end_latency_us"), "outcome": summary["outcome"],
            "stopped_at_seconds": summary["simulated_seconds"], "message": summary["message"],
            "late_torques": late_torques(out, summary["steps_completed"]),
            "host_steal_percent": host_steal_percent(summary), "misses_where_stolen": misses_where_stolen(out, summary),
            "misses_where_kernel_busy": misses_where_kernel_busy(out, summary),
            "wakeup_probe": wakeup_probe(summary), "misses_where_machine_late": misses_where_machine_late(out, summary),
            "plant_misses_on_late_wakeups": plant_misses_on_late_wakeups(out),
            "plant_misses_on_timeline_ticks": plant_misses_on_timeline_ticks(out),
            "writes_throttled": writes_throttled(summary), "kernel_threads": kernel_threads(summary),
            # realtime.pause_after_us: the run's releases moved later after a stall (real time given up, counted)
            "pauses": sum(t.get("pauses", 0) for t in summary["realtime"].values()),
            "paused_ms": sum(t.get("paused_ms", 0) for t in summary["realtime"].values())}


def measure(sbw, work, implementation, args, domains):
    """Sections 1-4 with every process on one DDS implementation (a variant of VARIANTS)."""
    impl = VARIANTS[implementation]
    rt_sets = REALTIME_SETS.get(implementation, [])
    slug = implementation.replace(", ", "_").replace(" ", "_")
    d = iter(domains)
    r = {}
    print("1/4 [%s] DDS ping-pong (2 processes)" % implementation)
    pp = launch(sbw, os.path.join(ROOT, "deployment", "pingpong-dds.yaml"), os.path.join(work, "pp_" + slug),
                next(d), sets=impl)
    rt_us = run_seconds(pp) / pp["steps_completed"] * 1e6
    r["pingpong"] = {"steps": pp["steps_completed"], "round_trip_us": rt_us, "one_way_us": rt_us / 2}

    print("2/4 [%s] paper scenario, lockstep, 7 processes" % implementation)
    ls = launch(sbw, os.path.join(ROOT, "deployment", "paper-distributed.yaml"),
                os.path.join(work, "ls_" + slug), next(d), args.lockstep_seconds, impl)
    step_us = run_seconds(ls) / ls["steps_completed"] * 1e6
    bound_us = HOPS_PER_STEP * rt_us / 2
    # A second floor: the CPU the step costs (every process on the network, from its step 0 to its
    # last step: run_cpu_seconds), spread over every CPU of the machine. A step shorter than that is
    # impossible however the hops overlap.
    cpus = (ls.get("host_cpu") or {}).get("cpus") or os.cpu_count()
    cpu_us = run_cpu_seconds(ls) / ls["steps_completed"] * 1e6
    r["lockstep"] = {"steps": ls["steps_completed"], "step_us": step_us, "steps_per_second": 1e6 / step_us,
                     "bound_us": bound_us, "fraction_of_bound": bound_us / step_us,
                     "cpu_us_per_step": cpu_us, "cpus": cpus, "cpu_bound_us": cpu_us / cpus,
                     "host_steal_percent": host_steal_percent(ls), "after_run_seconds": after_run_seconds(ls),
                     "writes_throttled": writes_throttled(ls)}
    print("3/4 [%s] launch to step 0; lockstep grouped in 3 processes (paper-hil.yaml, 2 hops per step)" % implementation)
    r["launch_to_step0_seconds"] = ls["launch_to_step0_seconds"]
    hil = launch(sbw, os.path.join(ROOT, "deployment", "paper-hil.yaml"), os.path.join(work, "hil_" + slug),
                 next(d), args.lockstep_seconds, impl)
    hil_us = run_seconds(hil) / hil["steps_completed"] * 1e6
    r["lockstep_3_processes"] = {"step_us": hil_us, "steps_per_second": 1e6 / hil_us, "bound_us": rt_us,
                                 "fraction_of_bound": rt_us / hil_us}

    print("4/4 [%s] real-time run at 1 kHz, %.0f s, 7 and 3 processes" % (implementation, args.realtime_seconds))
    rt = launch(sbw, os.path.join(ROOT, "deployment", "paper-distributed.yaml"),
                os.path.join(work, "rt_" + slug), next(d), args.realtime_seconds,
                ["mode=realtime"] + impl + rt_sets, must_complete=False, probe=args.wakeup_probe)
    r["realtime"] = plant_realtime(rt, os.path.join(work, "rt_" + slug))
    r["realtime"]["per_component"] = rt["realtime"]
    rt3 = launch(sbw, os.path.join(ROOT, "deployment", "paper-hil.yaml"), os.path.join(work, "rt3_" + slug),
                 next(d), args.realtime_seconds, ["mode=realtime"] + impl + rt_sets, must_complete=False,
                 probe=args.wakeup_probe)
    r["realtime_3_processes"] = plant_realtime(rt3, os.path.join(work, "rt3_" + slug))
    if args.fifo:
        print("   [%s] 7 processes, with real-time scheduling from the deployment" % implementation)
        chain = [("reference", 50), ("plant", 50), ("sensor", 49), ("observer", 48), ("controller", 47),
                 ("fault_injector", 46)]
        sched = ["mode=realtime"] + impl + rt_sets + [s for c, p in chain for s in (
            "components.%s.realtime.priority=%d" % (c, p), "components.%s.realtime.lock_memory=true" % c)]
        rts = launch(sbw, os.path.join(ROOT, "deployment", "paper-distributed.yaml"),
                     os.path.join(work, "rtf_" + slug), next(d), args.realtime_seconds, sched,
                     must_complete=False, probe=args.wakeup_probe)
        r["realtime_scheduled"] = plant_realtime(rts, os.path.join(work, "rtf_" + slug))
    return r


def print_table(results, args):
    r = results
    impls = list(VARIANTS)
    print()
    print("| measurement | " + " | ".join(impls) + " |")
    print("|---|" + "---|" * len(impls))
    if r.get("kdamonds_paused"):
        print("| machine: the host's DAMON threads (kdamond) | %s |" % " | ".join(
            ["off for the whole invocation (--kdamond-off)"] * len(impls)))
    idle = r.get("cpuidle", {})
    print("| machine: cpuidle driver, governor | %s |" % " | ".join(
        ["%s, %s" % (idle.get("driver"), idle.get("governor"))] * len(impls)))
    for name, label in (("other", "SCHED_OTHER"), ("fifo", "SCHED_FIFO 80"),
                        ("other_idle_polls", "SCHED_OTHER, idle CPUs poll (cyclictest's default)"),
                        ("other_at_end", "SCHED_OTHER, at the end of the invocation")):
        if name not in r["cyclictest"]:
            continue
        c = r["cyclictest"][name]
        text = ("not run: %s" % c["error"]) if "error" in c else (
            "wake-up p99 %s us, max %s us, %.2f %% later than 500 us, %.2f %% later than 1 ms%s" % (
                "> 2000" if c["p99_us"] is None else c["p99_us"], c["max_us"], 100 * c["later_than_500us"],
                100 * c["later_than_1ms"], " (more than 1 % beyond the 2 ms histogram)" if c["note"] else ""))
        print("| machine: cyclictest 1 kHz, %s, 2 threads | %s |" % (label, " | ".join([text] * len(impls))))
    for key, when in (("pipe", ""), ("pipe_idle_polls", ", idle CPUs poll")):
        pipe = r[key]
        text = ("not run: %s" % pipe["error"]) if "error" in pipe else \
            "p50 %.1f us, mean %.1f us, p99 %.1f us" % (pipe["p50_us"], pipe["mean_us"], pipe["p99_us"])
        print("| machine: pipe round trip, 2 processes%s | %s |" % (when, " | ".join([text] * len(impls))))
    for key, when in (("pipe_chain", " (the seven-process loop's 5 hops)"),
                      ("pipe_chain_at_end", " (5 hops), at the end of the invocation"),
                      ("pipe_chain_2", " (the three-process loop's 2 hops: rig -> ecu -> rig)"),
                      ("pipe_chain_2_at_end", " (2 hops), at the end of the invocation")):
        if key in r:
            pc = r[key]
            print("| machine: a chain of %d processes over pipes at 1 kHz%s | %s |" % (pc["hops"], when, " | ".join(
                ["latency p50 %.0f us, p99 %.0f us, max %.0f us; %.2f %% of periods missed (back after the next "
                 "release)" % (pc["p50_us"], pc["p99_us"], pc["max_us"], 100 * pc["miss_rate"])] * len(impls))))

    dp = r["ddsperf"]
    print("| Cyclone DDS alone: ddsperf ping-pong round trip | %s |" % " | ".join(
        [("not run: %s" % dp["error"]) if "error" in dp else "p50 %.1f us, mean %.1f us, p99 %.1f us" % (
            dp["p50_us"], dp["mean_us"], dp["p99_us"])] * len(impls)))

    def steal_text(run):
        return "-" if run.get("host_steal_percent") is None else "%.1f %%" % run["host_steal_percent"]

    def split_text(w):  # a misses_split: the seconds above its threshold, and the others
        if not w or not w["seconds"]:
            return "- (no host_cpu.csv)"
        above, calm = w["seconds_above"], w["seconds"] - w["seconds_above"]
        rate = lambda misses, seconds: ("%.0f misses/s" % (misses / seconds)) if seconds else "-"
        return "in the %d s above it: %s; in the other %d s: %s" % (
            above, rate(w["misses_in_seconds_above"], above), calm,
            rate(w["misses"] - w["misses_in_seconds_above"], calm))

    def throttled_text(run):
        w = run.get("writes_throttled")
        return "- (not counted)" if w is None else "%d (%.3f s)" % (w["writes"], w["seconds"])

    def kernel_text(run):
        k = run.get("kernel_threads")
        return "-" if k is None else "%.1f ms/s (most: %s, %.1f ms/s)" % (
            k["ms_per_second"], k["top"], k["top_ms_per_second"])

    def row(label, fmt):
        print("| %s | %s |" % (label, " | ".join(fmt(r[i]) for i in impls)))

    row("DDS ping-pong round trip, 2 processes (mean over the run)", lambda x: "%.0f us = %.1fx the pipe's mean" % (
        x["pingpong"]["round_trip_us"], x["pingpong"]["round_trip_us"] / pipe["mean_us"]))
    row("lockstep, 7 processes", lambda x: "%.0f us/step, **%.0f steps/s** (target >= 2000)" % (
        x["lockstep"]["step_us"], x["lockstep"]["steps_per_second"]))
    row("lockstep, 7 processes: then the recorder's process on the logs", lambda x: (
        "%.2f s for %d steps" % (x["lockstep"]["after_run_seconds"], x["lockstep"]["steps"])
        if x["lockstep"].get("after_run_seconds") else "- (live)"))
    row("lockstep step vs bound (5 hops x one way)", lambda x: "%.0f us bound: %.0f %% (target >= 70 %%)" % (
        x["lockstep"]["bound_us"], 100 * x["lockstep"]["fraction_of_bound"]))
    row("lockstep, 7 processes: CPU per step, and that over the CPUs (a floor of the step)", lambda x: (
        "%.0f us of CPU over %d CPUs = %.0f us: the step is %.0f %% of this floor" % (
            x["lockstep"]["cpu_us_per_step"], x["lockstep"]["cpus"], x["lockstep"]["cpu_bound_us"],
            100 * x["lockstep"]["cpu_bound_us"] / x["lockstep"]["step_us"])))
    row("lockstep, 7 processes: host CPU stolen by the hypervisor", lambda x: steal_text(x["lockstep"]))
    row("lockstep, 7 processes: writes blocked for acknowledgments", lambda x: throttled_text(x["lockstep"]))
    row("lockstep, 3 processes", lambda x: "%.0f us/step, %.0f steps/s; %.0f %% of its bound" % (
        x["lockstep_3_processes"]["step_us"], x["lockstep_3_processes"]["steps_per_second"],
        100 * x["lockstep_3_processes"]["fraction_of_bound"]))
    row("launch to step 0", lambda x: "%.3f s" % x["launch_to_step0_seconds"])

    def rt(key, label):
        if key not in r[impls[0]]:
            return
        row(label + ": plant deadline misses", lambda x: "%d of %d = **%.2f %%**; %s after %.1f s%s" % (
            x[key]["plant_deadline_misses"], x[key]["plant_steps"], 100 * x[key]["plant_miss_rate"],
            x[key]["outcome"], x[key]["stopped_at_seconds"],
            "; paused %d times, %.0f ms" % (x[key]["pauses"], x[key]["paused_ms"]) if x[key].get("pauses") else ""))
        row(label + ": latency sensor -> torque", lambda x: "p50 %.0f us, p99 %.0f us" % (
            (x[key]["end_to_end_latency_us"] or {}).get("p50", 0), (x[key]["end_to_end_latency_us"] or {}).get("p99", 0)))
        row(label + ": host CPU stolen by the hypervisor", lambda x: steal_text(x[key]))
        row(label + ": writes blocked for acknowledgments", lambda x: throttled_text(x[key]))
        row(label + ": CPU of the kernel's own threads", lambda x: kernel_text(x[key]))
        row(label + ": deadline misses (all components) by the seconds' steal, more than %.0f %% or not" % STOLEN,
            lambda x: split_text(x[key].get("misses_where_stolen")))
        row(label + ": deadline misses (all components) by the seconds' kernel threads, more than %.0f ms or not"
            % KERNEL_BUSY_MS, lambda x: split_text(x[key].get("misses_where_kernel_busy")))
        row(label + ": the machine's own wake-ups beside it at 1 kHz (--wakeup-probe): later than 500 us",
            lambda x: "- (no probe)" if not x[key].get("wakeup_probe") else "%.2f %% of %d, latest %.0f us (%s)" % (
                100 * x[key]["wakeup_probe"]["later_than_500us"], x[key]["wakeup_probe"]["wakeups"],
                x[key]["wakeup_probe"]["max_us"], x[key]["wakeup_probe"]["policy"]))
        row(label + ": deadline misses (all components) by the seconds in which the probe woke late or not",
            lambda x: split_text(x[key].get("misses_where_machine_late")))
        row(label + ": periods in which the probe woke late on some CPU (the floor of a loop on every CPU)",
            lambda x: "- (no probe)" if not x[key].get("wakeup_probe") else "%.2f %% (%d CPUs)" % (
                100 * x[key]["wakeup_probe"]["periods_late_on_some_cpu"], x[key]["wakeup_probe"]["cpus"]))
        for field, what, none in (("plant_misses_on_late_wakeups", "a late probe wake-up", "- (no probe)"),
                                  ("plant_misses_on_timeline_ticks", "the launcher's once-a-second timeline work",
                                   "- (no tick_ns)")):
            row(label + ": plant misses with %s in their window (chance)" % what,
                lambda x, field=field, none=none: none if not x[key].get(field) else "%d of %d (%.1f %%; %.1f %%)" % (
                    x[key][field]["in_window"], x[key][field]["misses"],
                    100 * x[key][field]["in_window"] / max(1, x[key][field]["misses"]), 100 * x[key][field]["chance"]))
        row(label + ": torques applied late (whole run / its last 100 steps)", lambda x: (
            "%.1f %% / %.1f %%" % (100 * x[key]["late_torques"]["share"],
                                   100 * x[key]["late_torques"]["share_last_100_steps"])
            if x[key].get("late_torques") else "- (no CSV recording)"))

    rt("realtime", "real time 1 kHz, %.0f s, 7 processes" % args.realtime_seconds)
    rt("realtime_3_processes", "real time 1 kHz, %.0f s, 3 processes" % args.realtime_seconds)
    rt("realtime_scheduled", "real time 1 kHz, 7 processes, SCHED_FIFO along the chain")


# Column -> the overrides of every run in it. The last column is Cyclone DDS
# with dds.step_on_receive off (the loop thread waits for every sample): the
# effect of running steps on the receive thread, measured side by side.
VARIANTS = {
    "fastdds": ["dds.implementation=fastdds"],
    "cyclonedds": ["dds.implementation=cyclonedds"],
    "cyclonedds, step_on_receive off": ["dds.implementation=cyclonedds", "dds.step_on_receive=false"],
    "cyclonedds, observers after run": ["dds.implementation=cyclonedds", "dds.observers=after_run"],
    "cyclonedds, observers after run, idle CPUs poll": ["dds.implementation=cyclonedds", "dds.observers=after_run"],
}
# Overrides of a variant's real-time runs only (the paper deployments; the ping-pong has no plant).
# PM QoS is host-wide: one process's request (the plant's) holds every CPU out of a halt.
REALTIME_SETS = {"cyclonedds, observers after run, idle CPUs poll": ["components.plant.realtime.cpu_dma_latency_us=0"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--lockstep-seconds", type=float, default=10.0)
    ap.add_argument("--realtime-seconds", type=float, default=60.0)
    ap.add_argument("--cyclictest-seconds", type=int, default=20)
    ap.add_argument("--no-fifo", dest="fifo", action="store_false", help="skip the SCHED_FIFO runs")
    ap.add_argument("--no-wakeup-probe", dest="wakeup_probe", action="store_false",
                    help="real-time runs without sbw launch --wakeup-probe (a wake-up a millisecond less)")
    ap.add_argument("--variants", default=";".join(VARIANTS),
                    help="the columns to measure, separated by ';' (default: all of %s)" % "; ".join(VARIANTS))
    ap.add_argument("--json", default=os.path.join(ROOT, "runs", "bench_distributed.json"))
    ap.add_argument("--kdamond-off", action="store_true",
                    help="the host's DAMON threads off for the whole invocation, on again at its end (root)")
    args = ap.parse_args()
    if args.kdamond_off and "on" not in kdamond_states().values():
        sys.exit("--kdamond-off: no kdamond is on here (%s)" % (kdamond_states() or "no DAMON sysfs interface"))
    with KdamondsPaused() if args.kdamond_off else contextlib.nullcontext() as paused:
        run_invocation(ap, args, paused.paused if args.kdamond_off else [])


def run_invocation(ap, args, kdamonds_paused):
    names = [v.strip() for v in args.variants.split(";") if v.strip()]
    for name in names:
        if name not in VARIANTS:
            ap.error("--variants: unknown '%s' (known: %s)" % (name, "; ".join(VARIANTS)))
    for v in list(VARIANTS):
        if v not in names:
            del VARIANTS[v]
    sbw = os.path.join(args.build, "sbw")
    work = tempfile.mkdtemp(prefix="sbw_bench_")
    results = {"kdamonds_paused": kdamonds_paused}
    if kdamonds_paused:
        print("the host's DAMON threads are off for this invocation: %s" % ", ".join(kdamonds_paused))

    print("0/4 the machine: cyclictest at 1 kHz, %d s, without and with SCHED_FIFO; a pipe round trip; "
          "chains of 5 and 2 processes over pipes at 1 kHz"
          % args.cyclictest_seconds)
    results["cpuidle"] = cpuidle()
    results["cyclictest"] = {"other": cyclictest(args.cyclictest_seconds, False),
                             "fifo": cyclictest(args.cyclictest_seconds, True),
                             "other_idle_polls": cyclictest(args.cyclictest_seconds, False, idle_polls=True)}
    results["pipe"] = pipe_round_trip(args.build)
    results["pipe_idle_polls"] = pipe_round_trip(args.build, idle_polls=True)
    results["pipe_chain"] = pipe_chain(args.build, args.cyclictest_seconds)
    results["pipe_chain_2"] = pipe_chain(args.build, args.cyclictest_seconds, hops=2)
    results["ddsperf"] = ddsperf_round_trip(5)
    os.makedirs(os.path.dirname(args.json), exist_ok=True)

    def save():  # after every part: a failure later loses nothing measured before it
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)

    save()
    for i, variant in enumerate(VARIANTS):  # 6 domains each from 94-99 down, above the tests' 10-59
        results[variant] = measure(sbw, work, variant, args, range(94 - 6 * i, 100 - 6 * i))
        save()
    # The machine once more at the end: a shared host's noise changes within
    # the invocation (2026-12-18: 7 % of wake-ups later than 500 us at the
    # start, 0.6 % ten minutes later), so the loop's rows are bracketed.
    print("5/4 the machine again: cyclictest at 1 kHz, %d s, without SCHED_FIFO; the pipe chains"
          % args.cyclictest_seconds)
    results["cyclictest"]["other_at_end"] = cyclictest(args.cyclictest_seconds, False)
    results["pipe_chain_at_end"] = pipe_chain(args.build, args.cyclictest_seconds)
    results["pipe_chain_2_at_end"] = pipe_chain(args.build, args.cyclictest_seconds, hops=2)
    save()
    print_table(results, args)
    print("\nresults: %s" % args.json)


if __name__ == "__main__":
    main()
