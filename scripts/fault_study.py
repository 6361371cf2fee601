#!/usr/bin/python3
"""Where fault compensation matters: the fault-tolerant controller against the
same law without compensation, at three actuator fault sizes, for both
observer inputs (the applied torque u, as in the paper's eq. 20/51, or the
commanded u_m). Runs 12 one-process 30 s runs of deployment/paper.yaml and
deployment/paper-no-ftc.yaml with --set overrides, writes each run's
summary.json to docs/faults/summaries/ and the table to docs/faults/study.md.

Usage: scripts/fault_study.py [--build build] [--out docs/faults] [--runs runs/fault-study] [--duration 30]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FAULTS = [(0.8, 5.0), (0.8, 15.0), (0.1, 5.0)]  # (eta, u_k): the paper's, a larger bias, a near-total loss
CONTROLLERS = [("paper", "with fault compensation"), ("paper-no-ftc", "without")]
INPUTS = [("applied", "u (applied, eq. 20)"), ("commanded", "u_m (commanded)")]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "faults"))
    ap.add_argument("--runs", default=os.path.join(ROOT, "runs", "fault-study"))
    ap.add_argument("--duration", type=float, default=30.0)
    args = ap.parse_args()
    sbw = os.path.join(args.build, "sbw")
    os.makedirs(os.path.join(args.out, "summaries"), exist_ok=True)
    rows = []
    total = len(FAULTS) * len(CONTROLLERS) * len(INPUTS)
    n = 0
    for eta, u_k in FAULTS:
        for torque_input, _ in INPUTS:
            for deployment, _ in CONTROLLERS:
                n += 1
                tag = "%s-eta%g-uk%g-%s" % (deployment, eta, u_k, torque_input)
                out = os.path.join(args.runs, tag)
                cmd = [sbw, "run", "deployment/%s.yaml" % deployment, "--out", out, "--quiet",
                       "--duration", str(args.duration),
                       "--set", "faults.paper.params.eta=%g" % eta, "--set", "faults.paper.params.u_k=%g" % u_k,
                       "--set", "components.observer.params.torque_input=%s" % torque_input]
                print("[%d/%d] %s" % (n, total, " ".join(cmd[1:])), flush=True)
                rc = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                if rc.returncode not in (0, 3, 5):
                    sys.exit("run failed (exit %d): %s" % (rc.returncode, rc.stderr))
                with open(os.path.join(out, "summary.json")) as f:
                    s = json.load(f)
                s["wall_seconds"] = s["real_time_factor"] = None  # not a result; keeps the committed files stable
                with open(os.path.join(args.out, "summaries", tag + ".json"), "w") as f:
                    json.dump(s, f, indent=2)
                    f.write("\n")
                rows.append((eta, u_k, torque_input, deployment, s))
    with open(os.path.join(args.out, "study.md"), "w") as f:
        f.write("<!-- written by scripts/fault_study.py; do not edit -->\n")
        f.write("| fault (eta, u_k) | observer input | controller | verdict | max \\|chi_1\\|/mu | left the funnel at | "
                "peak \\|u_m\\| [N m] | rms error after 10 s [rad] |\n")
        f.write("|---|---|---|---|---|---|---|---|\n")
        for eta, u_k, torque_input, deployment, s in rows:
            first = s["funnel_violations"]["first_time"]
            f.write("| %g, %g N m | %s | %s | %s | %.3f | %s | %s | %s |\n" % (
                eta, u_k, dict(INPUTS)[torque_input], dict(CONTROLLERS)[deployment], s["verdict"],
                s["max_funnel_ratio"], "-" if first is None else "%.3f s" % first,
                "%.4g" % s["peak_abs_u_m"] if s["verdict"] != "diverged" else "(diverged at %.3f s)" % s["simulated_seconds"],
                "%.3g" % s["tracking_error"]["rms_after_settle"] if s["verdict"] != "diverged" else "-"))
    # The case where compensation decides: u_k = 15 N m, the observer fed the applied torque.
    subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "plot_run.py"),
                    os.path.join(args.runs, "paper-eta0.8-uk15-applied"), "--out", os.path.join(args.runs, "figures"),
                    "--compare", os.path.join(args.runs, "paper-no-ftc-eta0.8-uk15-applied"),
                    "--label", "with fault compensation", "--other-label", "without"], check=True, stdout=subprocess.DEVNULL)
    shutil.copy(os.path.join(args.runs, "figures", "comparison.png"), os.path.join(args.out, "uk15-applied.png"))
    print("wrote %s and uk15-applied.png" % os.path.join(args.out, "study.md"))


if __name__ == "__main__":
    main()
