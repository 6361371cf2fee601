#!/usr/bin/python3
"""Does watching a real-time run cost it deadlines? (issue 11)

The paper run in real time (paper.yaml, mode realtime, 1 kHz, one process)
for --duration seconds, alternately without and with --live and a Foxglove
WebSocket client (tests/mcap/live_client.mjs, npm @foxglove/ws-protocol)
subscribed to every channel, --repeat times each, interleaved. Reports per
variant the deadline misses and overruns summed over components, the worst
compute time, and for the watched runs how many samples the client got.

Usage: scripts/bench_live.py [--repeat 3] [--duration 10] [--port 18790]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(sbw, out, duration, live_port):
    shutil.rmtree(out, ignore_errors=True)
    cmd = [sbw, "run", os.path.join(ROOT, "deployment", "paper.yaml"), "--out", out, "--duration", str(duration),
           "--set", "mode=realtime", "--quiet"]
    client = None
    if live_port:
        cmd += ["--live", str(live_port)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    if live_port:
        client = subprocess.run(["node", os.path.join(ROOT, "tests", "mcap", "live_client.mjs"),
                                 f"ws://127.0.0.1:{live_port}", out, "10", "1"], capture_output=True, text=True)
    proc.wait()
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    rt = s["realtime"]
    misses = sum(c["deadline_misses"] for c in rt.values())
    overruns = sum(c["overruns"] for c in rt.values())
    worst = max(c["compute_us"]["max"] for c in rt.values())
    got = ""
    if client is not None:
        if client.returncode != 0:
            sys.exit(f"the live client failed: {client.stderr.strip()}")
        got = client.stdout.strip().split(";")[-1].strip()
    return misses, overruns, worst, got


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=10)
    ap.add_argument("--port", type=int, default=18790)
    ap.add_argument("--sbw", default=os.path.join(ROOT, "build", "sbw"))
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="sbw_bench_live_")
    rows = []
    try:
        for r in range(args.repeat):
            for live in (False, True):
                m, o, w, got = run(args.sbw, os.path.join(work, "run"), args.duration, args.port if live else 0)
                rows.append((live, m, o, w, got))
                print(f"round {r + 1}: {'with' if live else 'without'} live view: {m} misses, {o} overruns", file=sys.stderr)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    steps = int(args.duration * 1000)
    print(f"paper.yaml, real time at 1 kHz, {args.duration:g} s ({steps} steps x 9 components), "
          f"{args.repeat} interleaved runs each")
    print("| run | live view | deadline misses | overruns | worst compute [us] | client got |")
    print("|---|---|---|---|---|---|")
    for i, (live, m, o, w, got) in enumerate(rows):
        print(f"| {i // 2 + 1} | {'yes' if live else 'no'} | {m} | {o} | {w:.0f} | {got or '-'} |")


if __name__ == "__main__":
    main()
