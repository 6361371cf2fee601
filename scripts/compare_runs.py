#!/usr/bin/python3
"""Comparison table of several run directories (their summary.json), in Markdown.

Usage: scripts/compare_runs.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--out FILE]
Columns: max and RMS tracking error (after settling), max |chi_1|/mu, time
outside the funnel, control energy, peak |u_m|, chattering (total variation of u_m).
"""
import argparse
import json
import os


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    ap.add_argument("--out")
    args = ap.parse_args()
    lines = ["| controller | outcome | max error after 10 s [rad] | RMS error after 10 s [rad] | max abs(chi_1)/mu | "
             "time outside funnel [s] | control energy [N^2 m^2 s] | peak abs(u_m) [N m] | chattering TV(u_m) [N m] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for spec in args.runs:
        label, run = spec.split("=", 1)
        s = json.load(open(os.path.join(run, "summary.json")))
        te = s.get("tracking_error", {})
        lines.append("| %s | %s | %.3g | %.3g | %.3f | %.3f | %.4g | %.4g | %.4g |" % (
            label, s["outcome"], te.get("max_abs_after_settle", float("nan")), te.get("rms_after_settle", float("nan")),
            s.get("max_funnel_ratio", float("nan")), s.get("time_outside_funnel_s", float("nan")),
            s.get("control_energy", float("nan")), s.get("peak_abs_u_m", float("nan")),
            s.get("chattering_total_variation_u_m", float("nan"))))
    text = "\n".join(lines) + "\n"
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    print(text, end="")


if __name__ == "__main__":
    main()
