#!/usr/bin/python3
"""The campaign report's verdict map (scripts/campaign_report.py), on runs
made up here: a cell whose runs diverged is drawn unlike a held one even when
the diverged run's own max |chi_1|/mu is about 1 (it stops soon after it
leaves the funnel), the outline of the held region is one closed staircase,
and the axes carry units.

    campaign_report_test.py SOURCE_DIR
"""

import importlib.util
import os
import sys


def load_report(src):
    spec = importlib.util.spec_from_file_location("campaign_report", os.path.join(src, "scripts", "campaign_report.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run(eta, u_k, verdict, ratio):
    return {"variant": "ftc", "golden": 0, "axis_eta": eta, "axis_u_k": u_k, "verdict": verdict,
            "max_funnel_ratio": ratio}


def main():
    report = load_report(sys.argv[1])
    failures = []

    def check(ok, what):
        if not ok:
            failures.append(what)

    xs, ys = [0.1, 1.0], [0.0, 50.0]
    runs = [run(1.0, 0.0, "held", 0.95), run(0.1, 0.0, "held", 0.73),
            run(1.0, 50.0, "diverged", 1.03), run(0.1, 50.0, "violated", 1.2)]
    col = {"eta": "axis_eta", "u_k": "axis_u_k"}
    worst, ratio = report.cell_grid(runs, col, "eta", "u_k", xs, ys)
    check(worst == [[0, 0], [1, 2]], "worst verdict classes per cell: %s" % worst)
    held_face, held_hatch, held_text = report.cell_style(worst[0][1], ratio[0][1])
    div_face, div_hatch, div_text = report.cell_style(worst[1][1], ratio[1][1])
    check(held_hatch == "" and div_hatch != "", "a diverged cell is hatched, a held one is not")
    check(div_text == "div" and held_text == "0.95", "cell texts: %r, %r" % (div_text, held_text))
    # A diverged cell is red, a held cell green, whatever their ratios.
    from matplotlib import colors
    r, g, b = colors.to_rgb(div_face)[:3]
    check(r > 0.5 and g < 0.3, "diverged face %s is not red" % (div_face,))
    r, g, b = colors.to_rgb(held_face)[:3]
    check(g > r and g > b, "held face %s is not green" % (held_face,))

    # Held only in the bottom row: four edges around two cells, no gaps.
    xe, ye = report.edges(xs), report.edges(ys)
    segs = report.held_outline(worst, xe, ye)
    check(len(segs) == 6, "outline of two held cells side by side has %d segments, not 6" % len(segs))
    ends = {}
    for sx, sy in segs:
        for p in ((sx[0], sy[0]), (sx[1], sy[1])):
            ends[p] = ends.get(p, 0) + 1
    check(all(n == 2 for n in ends.values()), "the outline is not closed: %s" % ends)

    check(report.axis_label({"name": "u_k", "path": "faults.paper.params.u_k"}) == "u_k [N m]", "u_k has no unit")
    check(report.axis_label({"name": "period", "path": "faults.paper.schedule.periodic.period"}) == "period [s]",
          "period has no unit")

    for f in failures:
        print("FAIL:", f)
    print("campaign report: %d checks failed" % len(failures) if failures else "campaign report: all checks passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
