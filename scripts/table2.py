#!/usr/bin/python3
"""The paper's Table 2: execution time with and without dynamic surface control.

Usage: scripts/table2.py [--bench build/bench_paper_scenario] [--out DIR]
                         [--repetitions N] [--min-time S] [--horizons 30,50,100]

Runs, in one invocation of the Google Benchmark binary with the repetitions of
all cases randomly interleaved (so slow phases of a shared machine hit both
sides alike):
  BM_Table2/dsc:1/horizon:H  deployment/paper.yaml, H s of simulated time, no files
  BM_Table2/dsc:0/horizon:H  deployment/paper-no-dsc.yaml (exact d alpha_1/dt by AD)
  BM_ComponentStep/controller, BM_ComponentStep/controller_without_dsc
and writes DIR/table2.md (the table next to the paper's numbers, the machine)
and DIR/table2.json (the medians and the benchmark's raw JSON context).
Times are medians over the repetitions, min-max in brackets; ratios of the
medians and of the minima (the least disturbed repetition of each side).
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile

# Table 2 of the paper: simulated time -> (with DSC, without DSC) execution time [s].
PAPER = {30: (1.78, 2.54), 50: (2.56, 4.76), 100: (4.98, 7.23)}


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def build_description(build_dir):
    """Compiler and build type from the CMake cache next to the benchmark binary."""
    cache = {}
    try:
        with open(os.path.join(build_dir, "CMakeCache.txt")) as f:
            for line in f:
                if ":" in line and "=" in line and not line.startswith(("//", "#")):
                    key, value = line.rstrip("\n").split("=", 1)
                    cache[key.split(":", 1)[0]] = value
    except OSError:
        return "(no CMakeCache.txt found)"
    compiler = cache.get("CMAKE_CXX_COMPILER", "?")
    try:
        compiler = subprocess.run([compiler, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        pass
    return "%s with %s" % (cache.get("CMAKE_BUILD_TYPE", "?") or "without a build type", compiler)


def run_benchmarks(bench, horizons, repetitions, min_time):
    cases = "|".join("BM_Table2/dsc:[01]/horizon:%d$" % h for h in horizons)
    pattern = "^(%s|BM_ComponentStep/controller(_without_dsc)?$)" % cases
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as tmp:
        out = tmp.name
    cmd = [bench, "--benchmark_filter=" + pattern, "--benchmark_repetitions=%d" % repetitions,
           "--benchmark_enable_random_interleaving=true", "--benchmark_min_time=%g" % min_time,
           "--benchmark_out=" + out, "--benchmark_out_format=json", "--benchmark_report_aggregates_only=false"]
    print("running:", " ".join(cmd), file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True, stdout=sys.stderr)
    with open(out) as f:
        data = json.load(f)
    os.unlink(out)
    return data


def to_ms(b):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    return b["real_time"] * scale


def collect(data):
    """run_name -> list of per-repetition real times [ms]."""
    times = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "iteration" or b.get("error_occurred"):
            continue
        times.setdefault(b["run_name"], []).append(to_ms(b))
    return times


def summary(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default=os.path.join(root, "build", "bench_paper_scenario"))
    ap.add_argument("--out", default=os.path.join(root, "docs", "reproduction"))
    ap.add_argument("--repetitions", type=int, default=11)
    ap.add_argument("--min-time", type=float, default=0.5, help="seconds per repetition of each case")
    ap.add_argument("--horizons", default="30,50,100")
    args = ap.parse_args()
    if not os.access(args.bench, os.X_OK):
        sys.exit("no benchmark binary %s: run scripts/build.sh first" % args.bench)
    horizons = [int(h) for h in args.horizons.split(",")]

    data = run_benchmarks(args.bench, horizons, args.repetitions, args.min_time)
    times = collect(data)
    rows = []
    for h in horizons:
        dsc = times.get("BM_Table2/dsc:1/horizon:%d" % h)
        exact = times.get("BM_Table2/dsc:0/horizon:%d" % h)
        if not dsc or not exact:
            sys.exit("benchmark results missing for horizon %d s (see the output above)" % h)
        rows.append({"horizon_s": h, "dsc_ms": summary(dsc), "without_dsc_ms": summary(exact),
                     "ratio": statistics.median(exact) / statistics.median(dsc),
                     "ratio_of_minima": min(exact) / min(dsc),
                     "paper_s": PAPER.get(h)})
    step_dsc = times.get("BM_ComponentStep/controller")
    step_exact = times.get("BM_ComponentStep/controller_without_dsc")
    steps = None
    if step_dsc and step_exact:
        steps = {"dsc_ns": summary([t * 1e6 for t in step_dsc]),
                 "without_dsc_ns": summary([t * 1e6 for t in step_exact]),
                 "ratio": statistics.median(step_exact) / statistics.median(step_dsc),
                 "ratio_of_minima": min(step_exact) / min(step_dsc)}

    ctx = data.get("context", {})
    machine = "%s, %s logical CPUs, Linux %s, %s; this project built %s" % (
        cpu_model(), ctx.get("num_cpus", os.cpu_count()), platform.release(), ctx.get("date", ""),
        build_description(os.path.dirname(os.path.abspath(args.bench))))

    def span(s, fmt):
        return (fmt + " [" + fmt + "-" + fmt + "]") % (s["median"], s["min"], s["max"])

    lines = [
        "# Table 2: execution time with and without dynamic surface control",
        "",
        "Written by `scripts/table2.py` (%d interleaved repetitions of %g s per case). "
        "Medians, min-max in brackets; ratios of the medians and of the minima. Machine: %s." % (args.repetitions, args.min_time, machine),
        "",
        "| simulated time [s] | paper: with DSC [s] | paper: without DSC [s] | paper ratio | "
        "ours: with DSC [ms] | ours: without DSC [ms] | our ratio (medians) | our ratio (minima) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = r["paper_s"]
        paper = ("%.2f | %.2f | %.2f" % (p[0], p[1], p[1] / p[0])) if p else "- | - | -"
        lines.append("| %d | %s | %s | %s | %.3f | %.3f |" % (
            r["horizon_s"], paper, span(r["dsc_ms"], "%.1f"), span(r["without_dsc_ms"], "%.1f"), r["ratio"],
            r["ratio_of_minima"]))
    if steps:
        lines += ["", "One controller step on the inputs of t = 1 s (the rest of the loop excluded):", "",
                  "| | with DSC [ns] | without DSC [ns] | ratio (medians) | ratio (minima) |", "|---|---|---|---|---|",
                  "| controller step | %s | %s | %.3f | %.3f |" % (
                      span(steps["dsc_ns"], "%.0f"), span(steps["without_dsc_ns"], "%.0f"), steps["ratio"],
                      steps["ratio_of_minima"])]
    text = "\n".join(lines) + "\n"
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "table2.md"), "w") as f:
        f.write(text)
    # Paths of this machine stay out of the committed file: relative to the repository.
    if "executable" in ctx:
        ctx["executable"] = os.path.relpath(os.path.abspath(ctx["executable"]), root)
    with open(os.path.join(args.out, "table2.json"), "w") as f:
        json.dump({"machine": machine, "repetitions": args.repetitions, "min_time_s": args.min_time,
                   "rows": rows, "controller_step": steps, "benchmark_context": ctx}, f, indent=2)
        f.write("\n")
    print(text, end="")


if __name__ == "__main__":
    main()
