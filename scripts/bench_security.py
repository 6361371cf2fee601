#!/usr/bin/python3
"""The cost of DDS Security, measured side by side in one invocation.

For deployment/paper-distributed.yaml (7 processes) and paper-hil.yaml
(3 processes), in lockstep: the per-step time unsecured and secured at each
protection level (`dds.security.protection`: none = authentication and
access control only, sign = GMAC, encrypt = AES-GCM), in alternating rounds
so machine noise hits every configuration alike. Reports the median per-step
time and the secured/unsecured ratio. The security files are made by
`sbw security init` into a temporary directory.

Usage: scripts/bench_security.py [--build build] [--seconds 5] [--rounds 3]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_distributed import ROOT, launch, run_seconds  # noqa: E402

LEVELS = ["unsecured", "none", "sign", "encrypt"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    sbw = os.path.join(args.build, "sbw")
    work = tempfile.mkdtemp(prefix="sbw_bench_security_")
    rows = []
    for deployment, domain in (("paper-distributed.yaml", 97), ("paper-hil.yaml", 98)):
        path = os.path.join(ROOT, "deployment", deployment)
        sec = os.path.join(work, deployment + ".security")
        subprocess.run([sbw, "security", "init", path, "--set", "dds.security.directory=" + sec], check=True,
                       stdout=subprocess.DEVNULL)
        times = {level: [] for level in LEVELS}
        for r in range(args.rounds):
            for level in LEVELS:
                sets = [] if level == "unsecured" else [
                    "dds.security.enabled=true", "dds.security.directory=" + sec,
                    "dds.security.protection=" + level]
                out = os.path.join(work, "%s-%s-%d" % (deployment, level, r))
                s = launch(sbw, path, out, domain, args.seconds, sets)
                times[level].append(run_seconds(s) / s["steps_completed"] * 1e6)
        base = statistics.median(times["unsecured"])
        for level in LEVELS:
            med = statistics.median(times[level])
            rows.append((deployment, level, med, min(times[level]), med / base))
    print("\n| deployment | security | step, median [us] | step, min [us] | median / unsecured |")
    print("|---|---|---|---|---|")
    for d, level, med, mn, ratio in rows:
        print("| `%s` | %s | %.0f | %.0f | %.2f |" % (d, level, med, mn, ratio))


if __name__ == "__main__":
    main()
