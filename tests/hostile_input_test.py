#!/usr/bin/python3
"""Hostile input is bounded: every case of the corpus below - bad deployment
files and bad command lines - must exit non-zero (not by a signal) within
2 s of CPU time and 200 MB of memory, with a message that names the key or
the option. CPU time, not wall time: what the code spends on the input,
whatever else the machine does (a hang is caught by a 60 s wall-time
backstop; the refusals take 0.01-0.3 s of CPU).

The files are made from deployment/paper.yaml at test time (the big ones are
not committed). Usage: hostile_input_test.py SBW SOURCE_DIR
"""
import os
import resource
import subprocess
import sys
import tempfile

SBW, SRC = sys.argv[1], sys.argv[2]
PAPER = open(os.path.join(SRC, "deployment", "paper.yaml")).read()
work = tempfile.mkdtemp(prefix="sbw_hostile_")
MAX_SECONDS, MAX_MB = 2.0, 200  # CPU seconds, resident MB
HANG_SECONDS = 60.0  # wall time: only a backstop for a hang


def edited(old, new):
    assert old in PAPER, old
    return PAPER.replace(old, new, 1)


def file_case(name, text_or_bytes):
    path = os.path.join(work, name)
    mode = "wb" if isinstance(text_or_bytes, bytes) else "w"
    with open(path, mode) as f:
        f.write(text_or_bytes)
    return path


def laughs():
    lines = ['a0: &a0 ["x","x","x","x","x","x","x","x","x"]']
    for i in range(1, 10):
        prev = "*a%d" % (i - 1)
        lines.append("a%d: &a%d [%s]" % (i, i, ",".join([prev] * 9)))
    return "\n".join(lines) + "\n"


files = {
    "unknown_top_key": (edited("seed: 1", "sedd: 1"), "sedd: unknown key"),
    "unknown_param": (edited("substeps: 10", "substepz: 10"), "substepz"),
    "duplicate_key": (PAPER + "seed: 99\n", "duplicate key 'seed'"),
    "duplicate_component": (edited("  recorder:\n", "  plant:\n    type: plant\n  recorder:\n"), "duplicate key 'plant'"),
    "negative_seed": (edited("seed: 1", "seed: -1"), "seed: must be >= 0"),
    "huge_seed": (edited("seed: 1", "seed: 99999999999999999999"), "seed: must be an integer in"),
    "text_seed": (edited("seed: 1", "seed: abc"), "seed: must be an integer"),
    "zero_period": (edited("period: 0.001", "period: 0"), "period"),
    "nan_period": (edited("period: 0.001", "period: .nan"), "period: must be a"),
    "inf_duration": (edited("duration: 30.0", "duration: .inf"), "duration: must be a"),
    "absurd_duration": (edited("duration: 30.0", "duration: 1e12"), "duration: "),
    "negative_duration": (edited("duration: 30.0", "duration: -5"), "duration: must be > 0"),
    "fractional_steps": (edited("duration: 30.0", "duration: 0.0005"), "duration: must be a whole number of periods"),
    "negative_substeps": (edited("substeps: 10", "substeps: -2"), "substeps: must be in [1, 10000]"),
    "absurd_substeps": (edited("substeps: 10", "substeps: 1000000000"), "substeps: must be in [1, 10000]"),
    "bad_mode": (edited("mode: lockstep", "mode: fast"), "mode: must be one of"),
    "bad_transport": (edited("transport: local", "transport: udp"), "transport: must be one of"),
    "components_list": (PAPER[:PAPER.index("components:")] + "components: [a, b]\n", "components"),
    "unknown_type": (edited("type: plant", "type: warp_drive"), "warp_drive"),
    "no_components": (PAPER[:PAPER.index("components:")], "missing 'components'"),
    "syntax_error": (edited("seed: 1", "seed: [1, 2"), "YAML syntax error"),
    "unknown_fault_kind": (edited("kind: actuator.effectiveness", "kind: actuator.teleport"), "actuator.teleport"),
    "fault_bad_eta": (edited("eta: 0.8", "eta: 7"), "eta"),
    "non_scalar_key": (PAPER + "? [a, b]\n: 1\n", "keys must be plain scalars"),
    "empty_file": ("", "must be a YAML mapping"),
    "scalar_file": ("hello\n", "must be a YAML mapping"),
    "binary_garbage": (bytes(range(256)) * 4, "paper"),  # replaced below: the message names the file
    "deep_nesting": ("a: " + "[" * 10000 + "]" * 10000 + "\n", "nested too deeply"),
    "billion_laughs": (laughs(), "YAML nodes"),
    "big_file": ("".join("k%d: %d\n" % (i, i) for i in range(300000)), "bytes a deployment file may have"),
}
cases = []
for name, (content, expect) in files.items():
    path = file_case(name + ".yaml", content)
    if name == "binary_garbage":
        expect = path
    cases.append((name, ["validate", path], expect))
    if name in ("absurd_duration", "big_file", "deep_nesting", "duplicate_key"):
        cases.append((name + "_run", ["run", path, "--out", os.path.join(work, "out_" + name)], expect))

paper = os.path.join(SRC, "deployment", "paper.yaml")
out = os.path.join(work, "out")
a_file = file_case("plain.txt", "x")
cases += [
    ("dev_zero", ["run", "/dev/zero", "--out", out], "/dev/zero: not a regular file"),
    ("directory", ["run", work, "--out", out], "not a regular file"),
    ("missing_file", ["validate", os.path.join(work, "nope.yaml")], "nope.yaml: cannot open deployment file"),
    ("duration_negative", ["run", paper, "--out", out, "--duration", "-1"], "--duration -1: duration: must be > 0"),
    ("duration_zero", ["run", paper, "--out", out, "--duration", "0"], "--duration 0: duration: must be > 0"),
    ("duration_nan", ["run", paper, "--out", out, "--duration", "nan"], "--duration nan: duration: must be a finite"),
    ("duration_inf", ["run", paper, "--out", out, "--duration", "inf"], "--duration inf: duration: must be a finite"),
    ("duration_absurd", ["run", paper, "--out", out, "--duration", "1e12"], "--duration 1e12: duration:"),
    ("seed_huge", ["run", paper, "--out", out, "--seed", "99999999999999999999"], "--seed 99999999999999999999: seed"),
    ("seed_negative", ["run", paper, "--out", out, "--seed", "-3"], "--seed -3: seed: must be >= 0"),
    ("domain_out_of_range", ["run", paper, "--out", out, "--domain-id", "999"], "--domain-id 999: dds.domain_id"),
    ("out_empty", ["run", paper, "--out", ""], "--out: must name a directory"),
    ("out_is_a_file", ["run", paper, "--out", a_file], "exists and is not a directory"),
    ("set_unknown_path", ["validate", paper, "--set", "components.plant.params.warp=1"], "warp: unknown key"),
    ("set_malformed", ["validate", paper, "--set", "substeps"], "--set substeps: must be PATH=VALUE"),
    ("set_bad_value", ["validate", paper, "--set", "components.plant.params.substeps=-2"], "substeps: must be in"),
    ("set_through_scalar", ["validate", paper, "--set", "seed.x=1"], "--set seed.x=1"),
    ("unknown_option", ["run", paper, "--out", out, "--bogus"], "--bogus"),
    ("no_deployment", ["run"], "deployment is required"),
    ("campaign_dev_zero", ["campaign", "/dev/zero", "--dry-run"], "/dev/zero: not a regular file"),
]


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MAX_MB * 4 << 20, MAX_MB * 4 << 20))  # address space: a backstop


failures = []
for name, args, expect in cases:
    try:
        r = subprocess.run(["/usr/bin/time", "-f", "maxrss_kb=%M cpu_s=%U+%S", SBW] + args, capture_output=True,
                           text=True, errors="replace", timeout=HANG_SECONDS, preexec_fn=limit_memory)
    except subprocess.TimeoutExpired:
        failures.append("%s: still running after %.0f s" % (name, HANG_SECONDS))
        continue
    text = r.stdout + r.stderr
    usage = [l for l in r.stderr.splitlines() if l.startswith("maxrss_kb=")]
    rss_mb = int(usage[-1].split()[0].split("=")[1]) / 1024 if usage else -1
    seconds = sum(float(x) for x in usage[-1].split()[1].split("=")[1].split("+")) if usage else -1
    exit_line = [l for l in r.stderr.splitlines() if l.startswith("Command exited with non-zero status")]
    code = int(exit_line[-1].split()[-1]) if exit_line else (0 if "Command terminated" not in r.stderr else -1)
    ok = code not in (0, -1) and 0 <= seconds <= MAX_SECONDS and 0 <= rss_mb <= MAX_MB and expect in text
    print("%-24s exit %3d  %5.2f s CPU  %6.1f MB  %s" % (name, code, seconds, rss_mb, "ok" if ok else "FAIL"))
    if not ok:
        failures.append("%s: exit %d, %.2f s CPU, %.1f MB, expected %r in:\n%s" % (name, code, seconds, rss_mb, expect,
                                                                             text[-600:]))
print("%d cases" % len(cases))
if len(cases) < 40:
    failures.append("the corpus has fewer than 40 cases")
if failures:
    print("\n".join(failures))
    sys.exit(1)
