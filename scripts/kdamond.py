"""DAMON's kernel threads paused for a benchmark's run, and restored.

On the project's test VMs a DAMON context (kdamond.0: physical-address
monitoring with a "pageout" scheme, sampling every 500 ms) runs bursts of
2-6 ms every 500 ms, in pieces of up to 3.2 ms that no user thread can
preempt on their kernel (PREEMPT_NONE) - not even a SCHED_FIFO one
(docs/benchmarks/distributed-experiments.md, "The kernel's share"). To measure how much of a
real-time run's misses are its, a run can be made with the kdamonds off:

    with KdamondsPaused() as paused:   # root; nothing to do where none runs
        run()
    print(paused.paused)              # the kdamonds that were on, now on again

Only kdamonds that were "on" are switched off, and exactly those are
switched on again on leaving, also when the run raised. This changes the
host's memory reclaim for that while: an explicit benchmark option, never a
default.
"""

import glob
import os

ADMIN = "/sys/kernel/mm/damon/admin/kdamonds"


def kdamond_states():
    """{state file: "on" | "off"} of every kdamond the DAMON sysfs interface has."""
    states = {}
    for state in sorted(glob.glob(os.path.join(ADMIN, "[0-9]*", "state"))):
        with open(state) as f:
            states[state] = f.read().strip()
    return states


class KdamondsPaused:
    def __init__(self):
        self.paused = []

    def __enter__(self):
        for state, value in kdamond_states().items():
            if value == "on":
                self._write(state, "off")
                self.paused.append(state)
        return self

    def __exit__(self, *exc):
        for state in self.paused:
            self._write(state, "on")
        return False

    @staticmethod
    def _write(state, value):
        try:
            with open(state, "w") as f:
                f.write(value)
        except OSError as e:
            raise RuntimeError("cannot switch %s %s (root needed): %s" % (os.path.dirname(state), value, e)) from e
