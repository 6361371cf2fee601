#!/usr/bin/python3
"""What a CTest run skipped, and why; which tests failed.

Reads the JUnit files that `ctest --output-junit` wrote (one per run of the
suite) and prints:
  - every skipped test with its reason (GTEST_SKIP's message, or the last line
    a script printed before it exited 77), and how many were skipped;
  - with more than one file (scripts/test.sh --repeat N): per test that ever
    failed, in how many of the runs.
Exit status 0; the caller decides what a failure means.

Usage: ctest_outcomes.py JUNIT.xml [JUNIT.xml ...]
"""
import collections
import sys
import xml.etree.ElementTree as ET


def skip_reason(output):
    """The measured reason a test gave for its skip."""
    lines = [l.strip() for l in (output or "").splitlines()]
    for i, line in enumerate(lines):
        if line.endswith(": Skipped") or line == "Skipped":  # GoogleTest: "file:line: Skipped", then the message
            rest = [l for l in lines[i + 1:] if l and not l.startswith("[")]
            return rest[0] if rest else "(no reason given)"
    for line in reversed(lines):  # a script: its last words before exit 77
        if line:
            return line
    return "(no output)"


def read_run(path):
    """{test name: (status, output)} of one JUnit file."""
    outcomes = {}
    for case in ET.parse(path).getroot().iter("testcase"):
        status = case.get("status", "run")
        failed = case.find("failure") is not None or case.find("error") is not None
        skipped = case.find("skipped") is not None or status in ("notrun", "disabled")
        output = case.findtext("system-out") or ""
        outcomes[case.get("name")] = ("failed" if failed else "skipped" if skipped else "passed", output)
    return outcomes


def main(paths):
    runs = [read_run(p) for p in paths]
    skips = collections.OrderedDict()
    failures = collections.Counter()
    for run in runs:
        for name, (status, output) in sorted(run.items()):
            if status == "skipped":
                skips.setdefault(name, skip_reason(output))
            elif status == "failed":
                failures[name] += 1
    total = len(runs[-1]) if runs else 0
    print("skipped: %d of %d tests%s" % (len(skips), total, ":" if skips else ""))
    for name, reason in skips.items():
        print("  %s: %s" % (name, reason))
    if len(runs) > 1:
        print("failures over %d runs of the suite: %s" % (len(runs), "none" if not failures else ""))
        for name, n in failures.most_common():
            print("  %s: failed %d of %d" % (name, n, len(runs)))
    return 0


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1:]))
