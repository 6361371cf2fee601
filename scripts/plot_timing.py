#!/usr/bin/python3
"""Plots of a real-time run's timing distributions.

Usage: scripts/plot_timing.py RUN_DIR [--out DIR]

Reads the 1-us histograms a real-time run writes (RUN_DIR/timing.csv from
`sbw run`, RUN_DIR/processes/*.timing.csv from `sbw launch`; format in
components/run/timing_histograms.h) and writes:
  timing_input_age.png  per component: the distribution of the age of its
                        oldest input when it computed (publication -> use),
                        as a complementary CDF on log axes, so the tail
                        that makes deadline misses is visible; the period
                        (1 ms at 1 kHz) is marked
  timing_compute.png    per component: the distribution of its step()
                        compute time, the same way
Uses Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import csv
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_histograms(run_dir):
    """{quantity: {component: [(us, count), ...]}} over every timing file of the run."""
    files = glob.glob(os.path.join(run_dir, "timing.csv")) + sorted(
        glob.glob(os.path.join(run_dir, "processes", "*.timing.csv")))
    if not files:
        sys.exit("%s: no timing.csv or processes/*.timing.csv (only real-time runs write them)" % run_dir)
    out = {}
    for path in files:
        with open(path) as f:
            reader = csv.DictReader(f)
            if reader.fieldnames != ["component", "quantity", "us", "count"]:
                sys.exit("%s: not a timing histogram (header %s)" % (path, reader.fieldnames))
            for row in reader:
                out.setdefault(row["quantity"], {}).setdefault(row["component"], []).append(
                    (int(row["us"]), int(row["count"])))
    return out


def exceedance(bins):
    """(x, P[value >= x]) for a histogram of 1-us bins."""
    bins = sorted(bins)
    total = sum(c for _, c in bins)
    xs, ps, above = [], [], total
    for us, count in bins:
        xs.append(max(us, 1))
        ps.append(above / total)
        above -= count
    return xs, ps, total


def plot(histograms, title, path, period_us):
    fig, ax = plt.subplots(figsize=(8, 5))
    for component in sorted(histograms):
        xs, ps, total = exceedance(histograms[component])
        ax.step(xs, ps, where="post", label="%s (%d steps)" % (component, total))
    if period_us:
        ax.axvline(period_us, color="k", linestyle="--", linewidth=1, label="period %.0f us" % period_us)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("microseconds")
    ax.set_ylabel("fraction of steps at least this long")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print("wrote %s" % path)


def period_of(run_dir):
    try:
        import json
        with open(os.path.join(run_dir, "summary.json")) as f:
            s = json.load(f)
        return 1e6 * float(s["simulated_seconds"]) / int(s["steps_completed"])
    except (OSError, KeyError, ValueError, ZeroDivisionError):
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--out", help="where the PNGs go (default: RUN_DIR)")
    args = ap.parse_args()
    out = args.out or args.run_dir
    os.makedirs(out, exist_ok=True)
    h = read_histograms(args.run_dir)
    period = period_of(args.run_dir)
    if "input_age" in h:
        plot(h["input_age"], "Age of the oldest input at use, per component", os.path.join(out, "timing_input_age.png"),
             period)
    if "compute" in h:
        plot(h["compute"], "Compute time of step(), per component", os.path.join(out, "timing_compute.png"), period)


if __name__ == "__main__":
    main()
