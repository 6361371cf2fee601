"""A CPU limit for a benchmark's launches: a host that takes the CPUs away.

The machines this project runs on lose their vCPUs to the host for
milliseconds at unpredictable times (docs/benchmarks/distributed-experiments.md). To compare two
settings under that kind of stall on purpose, and again on another day, a
launch can run in a CPU cgroup with a CFS bandwidth limit: at most
`fraction` of one CPU per `period_us`. A run that uses its quota early in a
period is stopped, all of its processes at once, until the period ends -
as when the host takes the whole VM.

Needs root and the cgroup cpu controller (v1 at /sys/fs/cgroup/cpu, or v2
with "cpu" in cgroup.controllers).

    with CpuLimit(0.95) as limit:
        subprocess.run(cmd, preexec_fn=limit.enter)
"""

import os

V1_ROOT = "/sys/fs/cgroup/cpu"
V2_ROOT = "/sys/fs/cgroup"


class CpuLimit:
    def __init__(self, fraction, period_us=20000, name="sbw_bench_cpu_limit"):
        if not 0 < fraction:
            raise ValueError("the CPU limit must be > 0 (a fraction of one CPU), got %r" % fraction)
        self.fraction, self.period_us, self.name = fraction, period_us, name
        self.path = None
        self.tasks = None

    def __enter__(self):
        quota = max(1000, int(round(self.fraction * self.period_us)))
        try:
            if os.path.exists(os.path.join(V1_ROOT, "cpu.cfs_quota_us")):
                self.path = os.path.join(V1_ROOT, self.name)
                os.makedirs(self.path, exist_ok=True)
                self._write("cpu.cfs_period_us", self.period_us)
                self._write("cpu.cfs_quota_us", quota)
                self.tasks = os.path.join(self.path, "tasks")
            elif "cpu" in open(os.path.join(V2_ROOT, "cgroup.controllers")).read().split():
                self.path = os.path.join(V2_ROOT, self.name)
                os.makedirs(self.path, exist_ok=True)
                self._write("cpu.max", "%d %d" % (quota, self.period_us))
                self.tasks = os.path.join(self.path, "cgroup.procs")
            else:
                raise OSError("no cgroup cpu controller (neither %s nor cpu in %s/cgroup.controllers)"
                              % (V1_ROOT, V2_ROOT))
        except OSError as e:
            raise SystemExit("--cpu-limit needs root and the cgroup cpu controller: %s" % e)
        return self

    def _write(self, name, value):
        with open(os.path.join(self.path, name), "w") as f:
            f.write(str(value))

    def enter(self):
        """preexec_fn: moves the child (and so everything it starts) into the limited group."""
        with open(self.tasks, "w") as f:
            f.write(str(os.getpid()))

    def throttled(self):
        """(periods, throttled periods) so far, from cpu.stat."""
        stat = {}
        for line in open(os.path.join(self.path, "cpu.stat")):
            key, value = line.split()[:2]
            stat[key] = int(value)
        return stat.get("nr_periods", 0), stat.get("nr_throttled", 0)

    def __exit__(self, *exc):
        try:
            os.rmdir(self.path)  # empty once every launch has ended
        except OSError:
            pass
        return False
