#!/usr/bin/python3
"""How a chain's misses grow with its hops, beside the machine's own late wake-ups in the same seconds.

A period of the seven-process loop is a chain of wake-ups in sequence: the plant's release, then five
hops (sensor, observer, controller, fault injector, the torque back at the plant); a chain misses its
period when any one of them is held past the rest of it. If the machine holds a wake-up late with a
share p, independently, a chain of N hops (N + 1 wake-ups) misses about (N + 1) x p. This measures it
without any middleware: tests/bench/pipe_chain.cc with 2 to 5 hops (interleaved, ROUNDS times), each
run beside cyclictest
(one thread pinned to each CPU, SCHED_FIFO 99, --laptop: the host's idle policy) for the same seconds,
whose share of wake-ups later than 500 us is p; the chain at SCHED_OTHER and at SCHED_FIFO 50. Prints a
table and writes JSON.

Usage: scripts/bench_chain_hops.py [--build build] [--seconds 20] [--rounds 2] [--hops 2,3,5]
       [--policies other,fifo] [--json runs/bench_chain_hops.json]
"""
import argparse
import json
import os
import subprocess

from bench_distributed import cyclictest_histogram, later_share

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def one_run(build, hops, seconds, fifo):
    probe = subprocess.Popen(["cyclictest", "-q", "-m", "-t2", "-a", "-p99", "-i1000", "-D%d" % seconds, "-h2000",
                              "--laptop"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    cmd = [os.path.join(build, "bench_pipe_chain"), str(seconds * 1000), str(hops)]
    if fifo:  # every process of the chain at SCHED_FIFO 50 (below the probe)
        cmd = ["chrt", "-f", "50"] + cmd
    chain = subprocess.run(cmd, stdout=subprocess.PIPE, text=True, check=True)
    out, _ = probe.communicate()
    r = json.loads(chain.stdout)
    counts, overflows, _ = cyclictest_histogram(out)
    r["machine_late_share"] = later_share(counts, overflows, 500)
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--seconds", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--hops", default="2,3,5")
    ap.add_argument("--policies", default="other,fifo",
                    help="the chain's scheduling: other (SCHED_OTHER), fifo (chrt -f 50), or both")
    ap.add_argument("--json", default=os.path.join(ROOT, "runs", "bench_chain_hops.json"))
    args = ap.parse_args()
    hops = [int(h) for h in args.hops.split(",")]
    policies = [p.strip() for p in args.policies.split(",") if p.strip()]
    if any(p not in ("other", "fifo") for p in policies):
        ap.error("--policies: other and/or fifo")
    runs = []
    for rnd in range(args.rounds):
        for n in hops:
            for policy in policies:
                print("round %d/%d: %d hops, %s, %d s" % (rnd + 1, args.rounds, n, policy, args.seconds), flush=True)
                r = one_run(args.build, n, args.seconds, policy == "fifo")
                r["round"], r["policy"] = rnd, policy
                runs.append(r)
            os.makedirs(os.path.dirname(args.json), exist_ok=True)
            with open(args.json, "w") as f:  # after every run: a failure later loses nothing
                json.dump(runs, f, indent=2)
    print("\n| hops | chain's policy | periods missed | the machine beside it: late wake-ups (p) | (hops + 1) x p "
          "| missed / that |")
    print("|---|---|---|---|---|---|")
    for n, policy in [(n, policy) for n in hops for policy in policies]:
        rs = [r for r in runs if r["hops"] == n and r["policy"] == policy]
        missed = sum(r["misses"] for r in rs) / sum(r["periods"] for r in rs)
        p = sum(r["machine_late_share"] for r in rs) / len(rs)
        print("| %d | %s | %s = %.3f %% | %.3f %% | %.3f %% | %s |" % (
            n, "SCHED_FIFO 50" if policy == "fifo" else "SCHED_OTHER", " / ".join("%.3f %%" % (100 * r["miss_rate"]) for r in rs), 100 * missed, 100 * p, 100 * (n + 1) * p,
            "%.1f" % (missed / ((n + 1) * p)) if p > 0 else "-"))
    print("\nresults: %s" % args.json)


if __name__ == "__main__":
    main()
