#!/usr/bin/python3
"""Two settings of a real-time launch, compared in interleaved pairs.

The machine's noise changes within minutes (docs/benchmarks/distributed-experiments.md), so two
settings are only compared run against run: A, B, A, B, ... in one
invocation, each pair back to back, with cyclictest (SCHED_OTHER, 1 kHz, 2
threads) measured before the first and after the last pair. Per run: the
outcome (held / diverged, and when), the plant's deadline misses, the
end-to-end latency sensor -> torque p50 / p99, the worst |chi_1|/mu, and
the sensor's skipped steps (`late_state: skip`), and the share of torques
the plant applied a period or more late (exact with dds.observers:
after_run), over the run and its last 100 steps.

Usage: scripts/bench_realtime_pairs.py --a "sets" --b "sets" [--pairs 5]
       [--seconds 30] [--deployment deployment/paper-distributed.yaml]
       [--common "sets"] [--domain 78] [--json runs/bench_realtime_pairs.json]
       [--cpu-limit 0.95] [--b-build DIR]
SETS: --set overrides separated by ';', e.g.
  --a "components.sensor.params.late_state=skip"
  --b "components.sensor.params.late_state=measure"
  --common "dds.implementation=cyclonedds;dds.observers=after_run"
--cpu-limit F runs every launch in a CPU cgroup allowed F of one CPU per
20 ms (scripts/cpu_limit.py; root): a run that spends its quota early in a
period is stopped until the period ends, all its processes at once - the
stalls of a busy host, on purpose and the same for A and B. The share of
periods throttled is printed per run.
--b-build DIR runs B with DIR/sbw instead of --build's (a before / after
comparison of two builds: give both the same --a and --b, e.g. ""). Each
run reports its CPU (user + system of every process) per step.
--b-kdamond-off runs B with the host's DAMON threads switched off and on
again after each B run (scripts/kdamond.py; root): how much of the misses
the kernel's kdamond bursts cause. Each run reports the CPU the kernel's
own threads took (summary.json kernel_threads), and cyclictest runs once
more with them off at the end.
"""
import argparse
import contextlib
import json
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_distributed import (ROOT, cyclictest, host_steal_percent, kernel_threads, late_torques, launch,  # noqa: E402
                               misses_where_stolen)
from cpu_limit import CpuLimit  # noqa: E402
from kdamond import KdamondsPaused, kdamond_states  # noqa: E402


def split_sets(text):
    return [s.strip() for s in text.split(";") if s.strip()]


def one_run(sbw, deployment, out, domain, seconds, sets, cpu_limit=None):
    before = cpu_limit.throttled() if cpu_limit else (0, 0)
    summary = launch(sbw, deployment, out, domain, duration=seconds, sets=["mode=realtime"] + sets,
                     must_complete=False, preexec_fn=cpu_limit.enter if cpu_limit else None)
    after = cpu_limit.throttled() if cpu_limit else (0, 0)
    plant = summary["realtime"]["plant"]
    sensor = summary["realtime"].get("sensor", {})
    latency = summary.get("end_to_end_latency_us") or {}
    return {"outcome": summary["outcome"], "stopped_at_seconds": summary["simulated_seconds"],
            "plant_miss_rate": plant["deadline_misses"] / max(1, plant["steps"]),
            # torques used though published after the release: waited for (realtime.delayed_wait_us), or found by a
            # plant that itself started late
            "plant_waited_rate": plant.get("delayed_inputs_waited", 0) / max(1, plant["steps"]),
            "latency_p50_us": latency.get("p50"), "latency_p99_us": latency.get("p99"),
            "max_funnel_ratio": summary.get("max_funnel_ratio"),
            "sensor_stale_skipped_steps": sensor.get("stale_skipped_steps", 0),
            "cpu_us_per_step": 1e6 * summary["cpu_seconds"] / max(1, summary["steps_completed"]),
            "host_steal_percent": host_steal_percent(summary), "misses_where_stolen": misses_where_stolen(out, summary),
            "late_torques": late_torques(out, summary["steps_completed"]),
            "kernel_threads": kernel_threads(summary),
            "throttled_periods": (after[1] - before[1]) / max(1, after[0] - before[0]) if cpu_limit else None}


def describe(name, runs):
    held = sum(1 for r in runs if r["outcome"] == "completed")
    diverged_at = ["%.1f s" % r["stopped_at_seconds"] for r in runs if r["outcome"] != "completed"]
    misses = ["%.2f %%" % (100 * r["plant_miss_rate"]) for r in runs]
    waited = ["%.2f %%" % (100 * r.get("plant_waited_rate", 0)) for r in runs]
    p99 = ["%.0f" % (r["latency_p99_us"] or 0) for r in runs]
    late = ["%.1f / %.1f %%" % (100 * r["late_torques"]["share"], 100 * r["late_torques"]["share_last_100_steps"])
            if r["late_torques"] else "-" for r in runs]
    throttled = ["%.0f %%" % (100 * r["throttled_periods"]) for r in runs if r.get("throttled_periods") is not None]
    cpu = ["%.0f" % r["cpu_us_per_step"] for r in runs]
    steal = ["-" if r.get("host_steal_percent") is None else "%.1f" % r["host_steal_percent"] for r in runs]
    kernel = ["-" if not r.get("kernel_threads") else "%.1f" % r["kernel_threads"]["ms_per_second"] for r in runs]
    return ("%s: %d of %d completed%s; plant misses %s (median %.2f %%); "
"plant torques used though published after the release (delayed_inputs_waited) %s; latency p99 %s us; "
            "CPU per step %s us (median %.0f); host CPU stolen by the hypervisor %s %%; "
            "kernel threads %s ms/s; "
            "sensor steps skipped %s; torques applied late (run / last 100 steps) %s%s" % (
                name, held, len(runs), (", diverged at " + ", ".join(diverged_at)) if diverged_at else "",
                " / ".join(misses), 100 * statistics.median(r["plant_miss_rate"] for r in runs), " / ".join(waited),
                " / ".join(p99),
                " / ".join(cpu), statistics.median(r["cpu_us_per_step"] for r in runs), " / ".join(steal),
                " / ".join(kernel),
                " / ".join(str(r["sensor_stale_skipped_steps"]) for r in runs), "; ".join(late),
                ("; CPU limit's periods throttled " + " / ".join(throttled)) if throttled else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--deployment", default=os.path.join(ROOT, "deployment", "paper-distributed.yaml"))
    ap.add_argument("--a", required=True, help="overrides of setting A, ';'-separated")
    ap.add_argument("--b", required=True, help="overrides of setting B, ';'-separated")
    ap.add_argument("--common", default="dds.implementation=cyclonedds", help="overrides of both")
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--cyclictest-seconds", type=int, default=10)
    ap.add_argument("--domain", type=int, default=78, help="never one the tests use (they take 17-59)")
    ap.add_argument("--json", default=os.path.join(ROOT, "runs", "bench_realtime_pairs.json"))
    ap.add_argument("--b-build", help="build directory whose sbw runs B (default: --build's)")
    ap.add_argument("--b-kdamond-off", action="store_true", help="run B with DAMON's kdamonds off (root)")
    ap.add_argument("--cpu-limit", type=float, help="run the launches in a cgroup allowed this much of one CPU "
                    "per 20 ms (root)")
    args = ap.parse_args()
    binaries = {"A": os.path.join(args.build, "sbw"), "B": os.path.join(args.b_build or args.build, "sbw")}
    for sbw in binaries.values():
        if not os.path.exists(sbw):
            sys.exit("no %s: build first (scripts/build.sh)" % sbw)
    if args.b_kdamond_off and "on" not in kdamond_states().values():
        sys.exit("--b-kdamond-off: no kdamond is on here (%s)" % (kdamond_states() or "no DAMON sysfs interface"))
    common = split_sets(args.common)
    settings = {"A": common + split_sets(args.a), "B": common + split_sets(args.b)}
    results = {"deployment": args.deployment, "seconds": args.seconds, "settings": settings, "binaries": binaries,
               "cpu_limit": args.cpu_limit, "b_kdamond_off": args.b_kdamond_off,
               "cyclictest_start": cyclictest(args.cyclictest_seconds, fifo=False), "runs": {"A": [], "B": []}}
    with tempfile.TemporaryDirectory(prefix="sbw_rt_pairs_") as work, \
            (CpuLimit(args.cpu_limit) if args.cpu_limit else contextlib.nullcontext()) as limit:
        for i in range(args.pairs):
            for name in ("A", "B"):
                print("pair %d of %d, %s" % (i + 1, args.pairs, name), flush=True)
                paused = KdamondsPaused() if name == "B" and args.b_kdamond_off else contextlib.nullcontext()
                with paused:
                    r = one_run(binaries[name], args.deployment, os.path.join(work, "%s%d" % (name, i)), args.domain,
                                args.seconds, settings[name], limit)
                print("    %s at %.1f s, plant misses %.2f %%, p99 %s us, CPU %.0f us per step, "
                      "host CPU stolen %s %%%s" % (
                    r["outcome"], r["stopped_at_seconds"], 100 * r["plant_miss_rate"], r["latency_p99_us"],
                    r["cpu_us_per_step"], "-" if r["host_steal_percent"] is None else
                    "%.1f" % r["host_steal_percent"],
                    "" if limit is None else ", %.0f %% of the CPU limit's periods throttled"
                    % (100 * r["throttled_periods"])), flush=True)
                results["runs"][name].append(r)
    results["cyclictest_end"] = cyclictest(args.cyclictest_seconds, fifo=False)
    if args.b_kdamond_off:
        with KdamondsPaused():
            results["cyclictest_end_kdamond_off"] = cyclictest(args.cyclictest_seconds, fifo=False)
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump(results, f, indent=1)
    print()
    for key, when in (("start", "start"), ("end", "end"), ("end_kdamond_off", "end, kdamonds off")):
        if "cyclictest_" + key not in results:
            continue
        c = results["cyclictest_" + key]
        print("cyclictest SCHED_OTHER at the %s: %s" % (when, c.get("error") or "%.2f %% of wake-ups later than 500 us, "
                                                        "max %s us" % (100 * c["later_than_500us"], c["max_us"])))
    for name in ("A", "B"):
        print("%s = %s (%s%s)" % (name, "; ".join(settings[name]), binaries[name],
                                  ", kdamonds off" if name == "B" and args.b_kdamond_off else ""))
        print("  " + describe(name, results["runs"][name]))
    print("(%s)" % args.json)


if __name__ == "__main__":
    main()
