#!/usr/bin/python3
"""Plots of one run directory (the figures of the paper's section 5).

Usage: scripts/plot_run.py RUN_DIR [--out DIR] [--compare OTHER_RUN_DIR --label A --other-label B]

Reads RUN_DIR/recording.csv (see docs/deployment-format.md) and writes PNGs:
  tracking_error.png   chi_1 = y - y_d with the prescribed bounds +-mu(t), and
                       the same from 10 s on, zoomed to the steady state      (Fig. 4)
  states.png           delta_f, beta, yaw rate, steering rate and estimates    (Figs. 5-8)
  control.png          u_m and the applied torque u, fault windows shaded      (Fig. 9)
  comparison.png       with --compare: steering angles (Fig. 10), tracking
                       errors and u_m (Fig. 11) of both runs
Fault windows are shaded from the recording's NAME.active columns (or, in
older recordings, where eta < 1).
Uses Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fail(message):
    """A usage error: the message, exit 2 (as the sbw command's configuration errors)."""
    sys.stderr.write("error: " + message + "\n")
    sys.exit(2)


def read(run_dir):
    path = os.path.join(run_dir, "recording.csv")
    if not os.path.isfile(path):
        if os.path.isfile(os.path.join(run_dir, "recording.mcap")):
            fail("%s was recorded as MCAP, and this script reads recording.csv: open recording.mcap in "
                     "Foxglove, or run again with the recorder's format: csv (the default)" % run_dir)
        fail("%s: no recording.csv (the --out directory of `sbw run` or `sbw launch`)" % run_dir)
    with open(path) as f:
        rows = list(csv.reader(f))
    names = rows[0]
    cols = {n: [] for n in names}
    for r in rows[1:]:
        for n, v in zip(names, r):
            cols[n].append(float(v))
    return cols


def fault_activity(c):
    """1 where any fault is active: the NAME.active columns, else eta < 1."""
    active = [n for n in c if n.endswith(".active")]
    if active:
        return [1.0 if any(c[n][i] > 0 for n in active) else 0.0 for i in range(len(c["t"]))]
    return [1.0 if e < 1.0 else 0.0 for e in c["eta"]]


def shade_faults(ax, c):
    t, on = c["t"], fault_activity(c)
    start = None
    for i, a in enumerate(on):
        if a > 0 and start is None:
            start = t[i]
        if (a == 0 or i == len(on) - 1) and start is not None:
            ax.axvspan(start, t[i], color="tab:red", alpha=0.08, lw=0)
            start = None


def observer_gain_k1(run_dir):
    """k_1 of the run's fuzzy observer (deployment.resolved.yaml), or None."""
    path = os.path.join(run_dir, "deployment.resolved.yaml")
    if not os.path.exists(path):
        return None
    import yaml  # Debian python3-yaml
    with open(path) as f:
        d = yaml.safe_load(f)
    for comp in d.get("components", {}).values():
        if comp.get("type") == "fuzzy_observer":
            return float(comp["params"]["gains"][0])
    return None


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

    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5))
    for ax, zoom in zip(axes, (False, True)):
        idx = [i for i, x in enumerate(t) if x >= 10.0] if zoom else list(range(len(t)))
        tt = [t[i] for i in idx]
        ax.plot(tt, [c["chi_1"][i] for i in idx], label="tracking error $\\chi_1 = y - y_d$")
        ax.plot(tt, [c["mu"][i] for i in idx], "k--", lw=1, label="prescribed bounds $\\pm\\mu(t)$")
        ax.plot(tt, [-c["mu"][i] for i in idx], "k--", lw=1)
        shade_faults(ax, c)
        if zoom and tt:
            ax.set_xlim(tt[0], tt[-1])
            ax.set_ylim(-0.015, 0.015)
            ax.set_title("From 10 s on, zoomed: the steady state inside $\\pm\\mu_\\infty = \\pm 0.01$", fontsize=10)
        else:
            ax.set_title("Tracking error and performance bounds (faults shaded)")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("[rad]")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tracking_error.png"), dpi=110)
    plt.close(fig)

    two_states = max(abs(v) for v in c["x_hat_3"]) == 0 and max(abs(v) for v in c["x_hat_4"]) == 0
    panels = [("delta_f", "steering angle $\\delta_f$ [rad]", "x_hat_1"),
              ("beta", "sideslip angle $\\beta$ [rad]", None if two_states else "x_hat_2"),
              ("yaw_rate", "yaw rate [rad/s]", None if two_states else "x_hat_3"),
              ("delta_f_dot", "steering rate $\\dot\\delta_f$ [rad/s]", "x_hat_2" if two_states else "x_hat_4")]
    k1 = observer_gain_k1(args.run_dir)
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, (col, label, est) in zip(axes, panels):
        ax.plot(t, c[col], label="true")
        if col == "delta_f":
            ax.plot(t, c["y_d"], "k:", lw=1, label="$y_d$")
        if est == "x_hat_2" and two_states and k1 is not None:
            # x_hat_2 itself is offset by -k_1 e_1 (about +-2.4 rad/s here; docs/deviations.md):
            # the rate the observer implies for delta_f is x_hat_1' = x_hat_2 + k_1 e_1.
            ax.plot(t, [x + k1 * e for x, e in zip(c["x_hat_2"], c["e_1"])], "--", lw=1,
                    label="$\\hat x_2 + k_1 e_1$, the rate the observer implies ($\\hat x_2$ itself is offset by $-k_1 e_1$)")
        elif est is not None:
            ax.plot(t, c[est], "--", lw=1, label="estimate (" + est + ")")
        if col == "delta_f_dot":  # the first 0.5 s (observer start-up, up to ~10 rad/s) would hide the rest
            late = [abs(v) for x, v in zip(t, c[col]) if x >= 0.5]
            if late:
                ax.set_ylim(-1.5 * max(late), 1.5 * max(late))
                ax.set_title("(the start-up transient of the first 0.5 s is clipped)", fontsize=8)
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
        fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True)
        axes[0].plot(t, c["delta_f"], label=args.label)  # Fig. 10 of the paper: the steering angles
        axes[0].plot(o["t"], o["delta_f"], "--", label=args.other_label)
        axes[0].plot(t, c["y_d"], "k:", lw=1, label="$y_d$")
        axes[0].set_ylabel("$\\delta_f$ [rad]")
        axes[1].plot(t, [a - b for a, b in zip(c["delta_f"], c["y_d"])], label=args.label)
        axes[1].plot(o["t"], [a - b for a, b in zip(o["delta_f"], o["y_d"])], label=args.other_label)
        axes[1].set_ylabel("$\\delta_f - y_d$ [rad]")
        axes[2].plot(t, c["u_m"], label=args.label)
        axes[2].plot(o["t"], o["u_m"], label=args.other_label)
        axes[2].set_ylabel("$u_m$ [N m]")
        axes[2].set_xlabel("t [s]")
        # A diverging run would flatten the other: clip to the range of both after the start transient.
        late = [abs(v) for run in (c, o) for x, v in zip(run["t"], run["u_m"]) if x >= 0.1]
        late.sort()
        if late:
            limit = 1.5 * late[int(0.995 * (len(late) - 1))]
            if max(late) > 2 * limit:
                axes[2].set_ylim(-limit, limit)
                axes[2].set_title("(clipped: a run diverged)", fontsize=9)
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
