#!/usr/bin/python3
"""Plots of one run directory (the figures of the paper's section 5).

Usage: scripts/plot_run.py RUN_DIR [--out DIR] [--compare OTHER_RUN_DIR --label A --other-label B]

Reads RUN_DIR/recording.csv (see docs/deployment-format.md) and writes PNGs:
  tracking_error.png   chi_1 = y - y_d with the prescribed bounds +-mu(t)      (Fig. 4)
  states.png           delta_f, beta, yaw rate, steering rate and estimates    (Figs. 5-8)
  control.png          u_m and the applied torque u, fault windows shaded      (Fig. 9)
  comparison.png       with --compare: steering angle and u_m of both runs     (Figs. 10-11)
Uses Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(run_dir):
    path = os.path.join(run_dir, "recording.csv")
    with open(path) as f:
        rows = list(csv.reader(f))
    names = rows[0]
    cols = {n: [] for n in names}
    for r in rows[1:]:
        for n, v in zip(names, r):
            cols[n].append(float(v))
    return cols


def shade_faults(ax, c):
    t, eta = c["t"], c["eta"]
    start = None
    for i, e in enumerate(eta):
        if e < 1.0 and start is None:
            start = t[i]
        if (e >= 1.0 or i == len(eta) - 1) and start is not None:
            ax.axvspan(start, t[i], color="tab:red", alpha=0.08, lw=0)
            start = None


def finish_single(fig, ax, c, ylabel, title, path):
    """The common frame of a one-axis figure over time, faults shaded."""
    shade_faults(ax, c)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--out", help="output directory (default: RUN_DIR)")
    ap.add_argument("--compare", help="a second run directory to compare with")
    ap.add_argument("--label", default="with fault compensation")
    ap.add_argument("--other-label", default="without fault compensation")
    args = ap.parse_args()
    out = args.out or args.run_dir
    os.makedirs(out, exist_ok=True)
    c = read(args.run_dir)
    t = c["t"]

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t, c["chi_1"], label="tracking error $\\chi_1 = y - y_d$")
    ax.plot(t, c["mu"], "k--", lw=1, label="prescribed bounds $\\pm\\mu(t)$")
    ax.plot(t, [-m for m in c["mu"]], "k--", lw=1)
    finish_single(fig, ax, c, "[rad]", "Tracking error and performance bounds (faults shaded)",
                  os.path.join(out, "tracking_error.png"))

    two_states = max(abs(v) for v in c["x_hat_3"]) == 0 and max(abs(v) for v in c["x_hat_4"]) == 0
    panels = [("delta_f", "steering angle $\\delta_f$ [rad]", "x_hat_1"),
              ("beta", "sideslip angle $\\beta$ [rad]", None if two_states else "x_hat_2"),
              ("yaw_rate", "yaw rate [rad/s]", None if two_states else "x_hat_3"),
              ("delta_f_dot", "steering rate $\\dot\\delta_f$ [rad/s]", "x_hat_2" if two_states else "x_hat_4")]
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, (col, label, est) in zip(axes, panels):
        ax.plot(t, c[col], label="true")
        if col == "delta_f":
            ax.plot(t, c["y_d"], "k:", lw=1, label="$y_d$")
        if est is not None:
            ax.plot(t, c[est], "--", lw=1, label="estimate (" + est + ")")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("States and estimates" + (" (2-state observer: no estimates of beta and yaw rate)" if two_states else ""))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "states.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t, c["u_m"], label="command $u_m$")
    ax.plot(t, c["u"], lw=1, alpha=0.8, label="applied $u = \\eta u_m + u_k$")
    finish_single(fig, ax, c, "torque [N m]", "Control input (faults shaded)", os.path.join(out, "control.png"))

    if args.compare:
        o = read(args.compare)
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        axes[0].plot(t, [a - b for a, b in zip(c["delta_f"], c["y_d"])], label=args.label)
        axes[0].plot(o["t"], [a - b for a, b in zip(o["delta_f"], o["y_d"])], label=args.other_label)
        axes[0].set_ylabel("$\\delta_f - y_d$ [rad]")
        axes[1].plot(t, c["u_m"], label=args.label)
        axes[1].plot(o["t"], o["u_m"], label=args.other_label)
        axes[1].set_ylabel("$u_m$ [N m]")
        axes[1].set_xlabel("t [s]")
        for ax in axes:
            shade_faults(ax, c)
            ax.grid(alpha=0.3)
            ax.legend(loc="upper right", fontsize=8)
        fig.suptitle("With and without fault compensation")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "comparison.png"), dpi=110)
        plt.close(fig)
    print("figures in %s" % out)


if __name__ == "__main__":
    main()
