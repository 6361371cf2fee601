#!/usr/bin/python3
"""scripts/attribute_misses.py on a run made up here: which misses it puts on the
probe's late wake-ups and on tasks outside the loop, and which it does not.

    attribute_misses_test.py SOURCE_DIR
"""

import json
import os
import subprocess
import sys
import tempfile

MS = 1_000_000
T0 = 5_000 * MS  # step 0's release, CLOCK_MONOTONIC


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def perf_line(comm, pid, tid, cpu, t_ns, next_comm, next_tid):
    return ("%16s %5d/%-5d [%03d] %12.6f: sched:sched_switch: prev_comm=%s prev_pid=%d prev_prio=120 "
            "prev_state=S ==> next_comm=%s next_pid=%d next_prio=120\n" %
            (comm, pid, tid, cpu, t_ns / 1e9, comm, tid, next_comm, next_tid))


def main():
    source = sys.argv[1]
    run = tempfile.mkdtemp(prefix="attribute_misses_")
    # 2,000 steps; the plant missed steps 100 (a probe thread woke 3 ms late from
    # 99.5 ms on), 500 (a task outside the loop held CPU 1 for 800 us just before
    # its release), 900 (the loop's own process held CPU 0 as long: not outside
    # the loop) and 1500 (nothing anywhere).
    write(os.path.join(run, "processes", "plant.misses.csv"),
          "component,kind,first_step,steps,first_release_ns\n"
          "plant,steps,0,2000,%d\n" % T0 +
          "".join("plant,deadline_miss,%d,1,%d\n" % (k, T0 + k * MS) for k in (100, 500, 900, 1500)) +
          "plant,overrun,700,1,%d\n" % (T0 + 700 * MS))
    write(os.path.join(run, "processes", "plant.json"), json.dumps({"process": "plant", "pid": 100}))
    write(os.path.join(run, "summary.json"), json.dumps({"launcher_pid": 90}))
    write(os.path.join(run, "wakeup_probe.csv"),
          "cpu,scheduled_ns,late_us\n0,%d,3000.0\n" % (T0 + 99 * MS + MS // 2))
    trace = os.path.join(run, "perf.txt")
    lines = [perf_line("swapper/0", 0, 0, 0, T0, "swapper/0", 0), perf_line("swapper/1", 0, 0, 1, T0, "swapper/1", 0)]
    hog_from = T0 + 500 * MS - 900_000
    lines += [perf_line("swapper/1", 0, 0, 1, hog_from, "hog", 999),
              perf_line("hog", 999, 999, 1, hog_from + 800_000, "swapper/1", 0)]
    ours_from = T0 + 900 * MS - 900_000
    lines += [perf_line("swapper/0", 0, 0, 0, ours_from, "recvUC", 101),
              perf_line("recvUC", 100, 101, 0, ours_from + 800_000, "swapper/0", 0)]
    # The loop's own thread, the same work each time: 20 us pieces on CPU 0 at steps 1200-1208, and
    # 80 us pieces while the hog held CPU 1 (the loop's CPU slowed from outside, not taken).
    for k in range(9):
        at = T0 + (1200 + k) * MS
        lines += [perf_line("swapper/0", 0, 0, 0, at, "recvUC", 101),
                  perf_line("recvUC", 100, 101, 0, at + 20_000, "swapper/0", 0)]
    for k in range(4):
        at = hog_from + 100_000 + k * 150_000
        lines += [perf_line("swapper/0", 0, 0, 0, at, "recvUC", 101),
                  perf_line("recvUC", 100, 101, 0, at + 80_000, "swapper/0", 0)]
    lines += [perf_line("swapper/0", 0, 0, 0, T0 + 2000 * MS, "swapper/0", 0)]
    lines.sort(key=lambda line: float(line.split("]")[1].split(":")[0]))  # perf script's order: by time
    write(trace, "".join(lines))

    script = os.path.join(source, "scripts", "attribute_misses.py")
    out = subprocess.run([sys.executable, script, run, "--perf-script", trace, "--json"], capture_output=True,
                         text=True)
    if out.returncode != 0:
        sys.exit("attribute_misses.py failed:\n" + out.stderr)
    plant = json.loads(out.stdout)["components"]["plant"]
    failures = []

    def expect(what, got, want):
        if got != want:
            failures.append("%s: %r, expected %r" % (what, got, want))

    expect("steps", plant["steps"], 2000)
    expect("misses (the overrun is not one)", plant["misses"], 4)
    expect("misses with a late probe wake-up (step 100 only)", plant["with_a_late_probe_wakeup"], 1)
    # The probe's 3 ms late from 99.5 ms: the windows of steps 99-103 hold it, 5 of 2000.
    expect("the probe's chance", round(plant["probe_chance"] * 2000), 5)
    expect("misses in the trace", plant["in_trace"], 4)
    expect("misses with a CPU held outside the loop (step 500's hog, not 900's own thread)",
           plant["with_a_cpu_held_outside_the_loop"], 1)
    expect("by task", plant["by_task"], {"hog": 1})
    if not 0 < plant["perf_chance"] < 0.01:
        failures.append("perf chance %r: the hog's 0.8 ms is in the windows of two periods of 2000" %
                        plant["perf_chance"])
    # The loop's pieces: 80 us while the hog held CPU 1, 20 us otherwise (nine of 20 us and step 900's 800 us).
    pace = json.loads(out.stdout)["loop_pace"]
    expect("the loop's pieces while the hog held a CPU", pace.get("hog"), {"pieces": 4, "median_us": 80.0})
    expect("the loop's pieces otherwise", pace.get("otherwise"), {"pieces": 10, "median_us": 20.0})
    # The text form says the same, and a run without probe or trace is refused with its reason.
    text = subprocess.run([sys.executable, script, run, "--perf-script", trace], capture_output=True, text=True)
    if "plant" not in text.stdout or "hog 1" not in text.stdout or "80 us while hog held a CPU" not in text.stdout:
        failures.append("text output: " + text.stdout + text.stderr)
    os.remove(os.path.join(run, "wakeup_probe.csv"))
    refused = subprocess.run([sys.executable, script, run], capture_output=True, text=True)
    if refused.returncode == 0 or "--wakeup-probe" not in refused.stderr:
        failures.append("without probe or trace: exit %d, %s" % (refused.returncode, refused.stderr))
    if failures:
        sys.exit("\n".join(failures))
    print("ok")


if __name__ == "__main__":
    main()
