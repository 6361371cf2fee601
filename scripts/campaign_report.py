#!/usr/bin/python3
"""The report of a campaign: DIR/report.html (self-contained, figures
embedded), DIR/runs.csv and DIR/summary.md (the outcome counts and, per
variant, how many runs held in each cell of the report's axes, as Markdown
tables), from DIR/campaign.sqlite.

Usage: scripts/campaign_report.py DIR      (what `sbw report DIR` runs)

The page has: the campaign; the outcome counts per variant; per variant a
map of the worst verdict per cell over the report's two axes (x, y of the
campaign file; worst over the other axes and repeats), held cells shaded by
their worst max |chi_1|/mu, with the edge of the held region; the held
regions of all variants in one plot;
per-fault-window recovery; the worst runs with their parameters and, where
the recording was kept, its tracking error. Uses Debian's python3-matplotlib
and the standard library only.
"""
import base64
import csv
import html
import io
import json
import math
import os
import sqlite3
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import colors  # noqa: E402

CLIP = 2.0  # ratios above this (divergence) are drawn as this
warnings.filterwarnings("ignore", message="No contour levels were found")  # all held (or all not): no bound line
FAILED_VERDICTS = ("diverged", "failed", "timeout", "crashed")


def figure_html(fig, alt):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode()
    return '<img alt="%s" src="data:image/png;base64,%s">' % (html.escape(alt), data)


def load(dir_):
    # Read-only: a report never creates or changes the database.
    db = sqlite3.connect("file:%s?mode=ro" % os.path.abspath(os.path.join(dir_, "campaign.sqlite")), uri=True)
    db.row_factory = sqlite3.Row
    campaign = {r["key"]: r["value"] for r in db.execute("SELECT key, value FROM campaign")}
    runs = [dict(r) for r in db.execute("SELECT * FROM runs ORDER BY run_index")]
    windows = [dict(r) for r in db.execute("SELECT * FROM fault_windows")]
    return campaign, runs, windows


def write_csv(dir_, runs):
    path = os.path.join(dir_, "runs.csv")
    if not runs:
        open(path, "w").close()
        return
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(runs[0].keys()))
        w.writeheader()
        w.writerows(runs)


def ratio_of(run):
    r = run.get("max_funnel_ratio")
    if run["verdict"] in ("diverged", "timeout", "crashed", "failed") and (r is None or r < 1):
        return CLIP  # it did not end inside the funnel
    return CLIP if r is None else min(r, CLIP)


# A cell shows the worst verdict of its runs. A diverged run stops soon after
# it leaves the funnel, so its max |chi_1|/mu is near 1 like a held run's:
# the verdict, not the ratio, tells them apart.
SEVERITY = {"held": 0, "completed": 0, "violated": 1, "diverged": 2, "failed": 3, "timeout": 3, "crashed": 3}
CELL_STYLE = {  # verdict class -> (face colour, hatch, legend text)
    1: ("#f4a442", "", "violated: left the funnel, completed"),
    2: ("#b2182b", "///", "diverged"),
    3: ("#7f7f7f", "xx", "failed, timed out or crashed"),
}
# Units of the deployment keys campaigns vary, by the last part of the path.
UNITS = {"u_k": "N m", "torque_limit": "N m", "period": "s", "duration": "s", "start": "s", "phase": "s",
         "mean_duration": "s", "rate": "1/s", "noise_std": "rad", "eta": "-"}


def axis_label(axis):
    unit = UNITS.get(axis.get("path", "").split(".")[-1])
    return "%s [%s]" % (axis["name"], unit) if unit else axis["name"]


HELD_CMAP = plt.get_cmap("Greens_r")
HELD_NORM = colors.Normalize(vmin=0.0, vmax=1.6)  # ratio 0 dark green, 1 pale (1.6 keeps it visible)


def cell_style(severity, ratio):
    """(face colour, hatch, text) of a cell with this worst verdict class and worst ratio."""
    if severity == 0:
        return HELD_CMAP(HELD_NORM(ratio)), "", "%.2f" % ratio
    face, hatch, _ = CELL_STYLE[severity]
    if severity == 1:
        return face, hatch, ">%g" % CLIP if ratio >= CLIP else "%.2f" % ratio
    return face, hatch, {2: "div", 3: "fail"}[severity]


def cell_grid(mine, col, xname, yname, xs, ys):
    """Per cell (row y, column x): the worst verdict class and the worst ratio of its runs."""
    worst = [[None] * len(xs) for _ in ys]
    ratio = [[math.nan] * len(xs) for _ in ys]
    for r in mine:
        i, j = ys.index(r[col[yname]]), xs.index(r[col[xname]])
        sev = SEVERITY.get(r["verdict"], 3)
        worst[i][j] = sev if worst[i][j] is None else max(worst[i][j], sev)
        ratio[i][j] = ratio_of(r) if math.isnan(ratio[i][j]) else max(ratio[i][j], ratio_of(r))
    return worst, ratio


def held_outline(worst, xe, ye):
    """The edges between held cells and the others (or the grid's border): one
    staircase line per variant, never broken up as a contour of ratios is."""
    segs = []
    rows, cols = len(worst), len(worst[0])
    held = lambda i, j: 0 <= i < rows and 0 <= j < cols and worst[i][j] == 0
    for i in range(rows):
        for j in range(cols):
            if not held(i, j):
                continue
            if not held(i, j - 1):
                segs.append(((xe[j], xe[j]), (ye[i], ye[i + 1])))
            if not held(i, j + 1):
                segs.append(((xe[j + 1], xe[j + 1]), (ye[i], ye[i + 1])))
            if not held(i - 1, j):
                segs.append(((xe[j], xe[j + 1]), (ye[i], ye[i])))
            if not held(i + 1, j):
                segs.append(((xe[j], xe[j + 1]), (ye[i + 1], ye[i + 1])))
    return segs


def pad_limits(ax, xe, ye):
    """The grid's extent and a little more, so that an outline on its border is not cut by the frame."""
    dx, dy = 0.02 * (xe[-1] - xe[0]), 0.02 * (ye[-1] - ye[0])
    ax.set_xlim(xe[0] - dx, xe[-1] + dx)
    ax.set_ylim(ye[0] - dy, ye[-1] + dy)


def verdict_legend(fig, extra=()):
    from matplotlib.patches import Patch
    handles = [Patch(facecolor=HELD_CMAP(0.35), label="held: shade = worst max |chi_1|/mu")]
    handles += [Patch(facecolor=c, hatch=h, edgecolor="w" if h else None, label=t) for c, h, t in CELL_STYLE.values()]
    handles += list(extra)
    # Below the axes, so that it covers no cell and no line.
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=7, frameon=False)


def heatmaps(campaign, runs, axes):
    """Per variant: each cell's worst verdict (colour and hatching), the worst
    ratio of held cells as shade and number, and the outline of the held region;
    then the held regions of all variants in one plot."""
    xname, yname = campaign.get("report_x", ""), campaign.get("report_y", "")
    col = {a["name"]: a["column"] for a in axes}
    by_name = {a["name"]: a for a in axes}
    if xname not in col or yname not in col:
        return "", ""
    xs = sorted({r[col[xname]] for r in runs if r[col[xname]] is not None})
    ys = sorted({r[col[yname]] for r in runs if r[col[yname]] is not None})
    variants = json.loads(campaign["variants"])
    grid_like = len(xs) * len(ys) <= len([r for r in runs if not r["golden"]]) and len(xs) <= 60 and len(ys) <= 60
    parts, outlines = [], []
    from matplotlib.patches import Rectangle
    for v in variants:
        mine = [r for r in runs if r["variant"] == v and not r["golden"]]
        if not mine:
            continue
        fig, ax = plt.subplots(figsize=(5.6, 5.2))
        fig.subplots_adjust(bottom=0.27)
        if grid_like:
            worst, ratio = cell_grid(mine, col, xname, yname, xs, ys)
            xe, ye = edges(xs), edges(ys)
            for i in range(len(ys)):
                for j in range(len(xs)):
                    sev = worst[i][j]
                    if sev is None:
                        continue
                    face, hatch, text = cell_style(sev, ratio[i][j])
                    ax.add_patch(Rectangle((xe[j], ye[i]), xe[j + 1] - xe[j], ye[i + 1] - ye[i], facecolor=face,
                                           hatch=hatch, edgecolor="w", linewidth=0.5))
                    if len(xs) <= 12 and len(ys) <= 12:  # small grids: the numbers too
                        ax.text(xs[j], ys[i], text, ha="center", va="center", fontsize=7,
                                color="w" if sev >= 2 or ratio[i][j] < 0.5 else "k")
            segs = held_outline(worst, xe, ye)
            for sx, sy in segs:
                ax.plot(sx, sy, color="k", lw=2, solid_capstyle="projecting")
            outlines.append((v, segs))
            pad_limits(ax, xe, ye)
            sm = plt.cm.ScalarMappable(norm=HELD_NORM, cmap=HELD_CMAP)
            fig.colorbar(sm, ax=ax, label="held cells: worst max |chi_1|/mu", shrink=0.8)
            from matplotlib.lines import Line2D
            verdict_legend(fig, [Line2D([], [], color="k", lw=2, label="edge of the held region")])
        else:
            for sev in sorted({SEVERITY.get(r["verdict"], 3) for r in mine}):
                pts = [r for r in mine if SEVERITY.get(r["verdict"], 3) == sev]
                face = HELD_CMAP(0.35) if sev == 0 else CELL_STYLE[sev][0]
                ax.scatter([r[col[xname]] for r in pts], [r[col[yname]] for r in pts], color=face, s=18,
                           marker="o" if sev == 0 else "x" if sev >= 2 else "s")
            verdict_legend(fig)
        ax.set_xlabel(axis_label(by_name[xname]))
        ax.set_ylabel(axis_label(by_name[yname]))
        ax.set_title("%s: worst verdict per cell" % v, fontsize=10)
        parts.append('<figure>%s<figcaption>%s</figcaption></figure>' % (
            figure_html(fig, "heat map " + v), html.escape(v)))
    boundary = ""
    bounded = [o for o in outlines if o[1]]
    if outlines and not bounded:
        boundary = "<p>No variant holds anywhere in the grid.</p>"
    if bounded:
        fig, ax = plt.subplots(figsize=(6, 5.2))
        fig.subplots_adjust(bottom=0.22)
        xe, ye = edges(xs), edges(ys)
        for k, (v, segs) in enumerate(bounded):
            color = plt.get_cmap("tab10")(k % 10)
            off = (k - (len(bounded) - 1) / 2) * 0.012 * (xe[-1] - xe[0])  # side by side where outlines coincide
            for sx, sy in segs:
                ax.plot([x + off for x in sx], [y + off for y in sy], color=color, lw=2)
            ax.plot([], [], color=color, lw=2, label=v)
        pad_limits(ax, xe, ye)
        ax.set_xlabel(axis_label(by_name[xname]))
        ax.set_ylabel(axis_label(by_name[yname]))
        ax.set_title("The held region of each variant (every run of a cell held)", fontsize=10)
        fig.legend(loc="lower center", ncol=min(4, len(bounded)), fontsize=8, frameon=False)
        ax.grid(alpha=0.3)
        boundary = figure_html(fig, "held regions")
    return "\n".join(parts), boundary


def edges(values):
    if len(values) == 1:
        return [values[0] - 0.5, values[0] + 0.5]
    mids = [(a + b) / 2 for a, b in zip(values, values[1:])]
    return [values[0] - (mids[0] - values[0])] + mids + [values[-1] + (values[-1] - mids[-1])]


def recording_figure(run):
    path = os.path.join(run["recording"], "recording.csv")
    if not run["recording"] or not os.path.exists(path):
        return ""
    t, chi, mu = [], [], []
    with open(path) as f:
        rows = csv.reader(f)
        names = next(rows)
        it, ic, im = names.index("t"), names.index("chi_1"), names.index("mu")
        for row in rows:
            t.append(float(row[it]))
            chi.append(float(row[ic]))
            mu.append(float(row[im]))
    fig, ax = plt.subplots(figsize=(5.5, 2.4))
    ax.plot(t, chi, lw=1, label="chi_1")
    ax.plot(t, mu, "k--", lw=0.8)
    ax.plot(t, [-m for m in mu], "k--", lw=0.8)
    lim = max(0.05, 1.5 * max(mu))
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("t [s]")
    ax.grid(alpha=0.3)
    return figure_html(fig, "recording " + run["scenario_hash"])


def summary_markdown(campaign, runs, axes, variants, verdicts):
    """Outcome counts per variant, and per variant the held runs / runs in
    each (x, y) cell of the report's axes (over the other axes and repeats)."""
    out = ["# Campaign `%s`" % campaign.get("name", ""), "", campaign.get("description", ""), "",
           "%d runs (golden runs included); campaign file hash `%s`." % (len(runs), campaign.get("hash", "")), "",
           "| variant | " + " | ".join(verdicts) + " | runs | golden run |",
           "|---" * (len(verdicts) + 3) + "|"]
    for v in variants:
        mine = [r for r in runs if r["variant"] == v and not r["golden"]]
        golden = [r for r in runs if r["variant"] == v and r["golden"]]
        g = "%s, max ratio %s" % (golden[0]["verdict"], fmt(golden[0]["max_funnel_ratio"])) if golden else "-"
        out.append("| %s | %s | %d | %s |" % (v, " | ".join(str(sum(1 for r in mine if r["verdict"] == k))
                                                          for k in verdicts), len(mine), g))
    col = {a["name"]: a["column"] for a in axes}
    xname, yname = campaign.get("report_x", ""), campaign.get("report_y", "")
    if xname in col and yname in col:
        xs = sorted({r[col[xname]] for r in runs if r[col[xname]] is not None})
        ys = sorted({r[col[yname]] for r in runs if r[col[yname]] is not None})
        if len(xs) <= 20 and len(ys) <= 20:
            for v in variants:
                mine = [r for r in runs if r["variant"] == v and not r["golden"]]
                if not mine:
                    continue
                out += ["", "## %s: held runs / runs, %s (rows) by %s (columns)" % (v, yname, xname), "",
                        "| %s \\ %s | " % (yname, xname) + " | ".join(fmt(x) for x in xs) + " |",
                        "|---" * (len(xs) + 1) + "|"]
                for y in reversed(ys):
                    cells = []
                    for x in xs:
                        here = [r for r in mine if r[col[xname]] == x and r[col[yname]] == y]
                        cells.append("%d/%d" % (sum(1 for r in here if r["verdict"] == "held"), len(here))
                                     if here else "")
                    out.append("| %s | %s |" % (fmt(y), " | ".join(cells)))
    return "\n".join(out) + "\n"


def fmt(v, digits=4):
    if v is None:
        return "-"
    if isinstance(v, float):
        return "%.*g" % (digits, v)
    return html.escape(str(v))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    dir_ = sys.argv[1]
    if not os.path.isfile(os.path.join(dir_, "campaign.sqlite")):
        sys.stderr.write("error: %s is not a campaign directory (no campaign.sqlite)\n" % dir_)
        sys.exit(2)
    try:
        campaign, runs, windows = load(dir_)
    except sqlite3.Error as e:
        sys.stderr.write("error: %s/campaign.sqlite is not a campaign database: %s\n" % (dir_, e))
        sys.exit(2)
    write_csv(dir_, runs)
    axes = json.loads(campaign.get("axes", "[]"))
    variants = json.loads(campaign.get("variants", "[]"))
    verdicts = ["held", "violated", "diverged", "failed", "timeout", "crashed", "completed"]

    counts = "<table><tr><th>variant</th>%s<th>runs</th></tr>" % "".join("<th>%s</th>" % v for v in verdicts)
    for v in variants:
        mine = [r for r in runs if r["variant"] == v and not r["golden"]]
        counts += "<tr><td>%s</td>%s<td>%d</td></tr>" % (
            html.escape(v), "".join("<td>%d</td>" % sum(1 for r in mine if r["verdict"] == k) for k in verdicts),
            len(mine))
    counts += "</table>"

    maps, boundary = heatmaps(campaign, runs, axes)

    rec = ""
    if windows:
        by_variant = {}
        index = {r["scenario_hash"]: r for r in runs}
        for w in windows:
            r = index.get(w["scenario_hash"])
            if r is None or r["golden"]:
                continue
            by_variant.setdefault(r["variant"], []).append(w["recovery_time"])
        rec = "<table><tr><th>variant</th><th>fault windows</th><th>recovered</th><th>never left the band</th>" \
              "<th>not back by the next onset</th><th>median recovery [s]</th></tr>"
        for v, times in by_variant.items():
            back = sorted(t for t in times if t is not None and t > 0)
            rec += "<tr><td>%s</td><td>%d</td><td>%d</td><td>%d</td><td>%d</td><td>%s</td></tr>" % (
                html.escape(v), len(times), len(back), sum(1 for t in times if t == 0),
                sum(1 for t in times if t is not None and t < 0), fmt(back[len(back) // 2]) if back else "-")
        rec += "</table>"

    ranked = sorted((r for r in runs if not r["golden"]), key=lambda r: -ratio_of(r))[:10]
    worst = "<table><tr><th>variant</th>%s<th>seed</th><th>verdict</th><th>max |chi_1|/mu</th><th>first exit [s]</th>" \
            "<th>peak |u_m|</th><th>message</th><th>recording</th></tr>" % "".join(
                "<th>%s</th>" % html.escape(a["name"]) for a in axes)
    for r in ranked:
        worst += "<tr><td>%s</td>%s<td>%d</td><td class=\"%s\">%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td>" \
                 "<td>%s</td></tr>" % (
                     html.escape(r["variant"]), "".join("<td>%s</td>" % fmt(r[a["column"]]) for a in axes), r["seed"],
                     r["verdict"], r["verdict"], fmt(r["max_funnel_ratio"]),
                     fmt(r["first_exit_time"]) if (r["first_exit_time"] or -1) >= 0 else "-", fmt(r["peak_abs_u_m"]),
                     html.escape((r["message"] or "")[:120]), recording_figure(r))
    worst += "</table>"

    page = """<!doctype html>
<html><head><meta charset="utf-8"><title>Campaign %(name)s</title>
<style>
body { font-family: sans-serif; margin: 2em; max-width: 80em; }
table { border-collapse: collapse; margin: 1em 0; } td, th { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }
figure { display: inline-block; margin: 0.5em; } figcaption { text-align: center; }
.held { color: #060; } .violated, .diverged, .failed, .timeout, .crashed { color: #a00; font-weight: bold; }
pre { background: #f6f6f6; padding: 1em; overflow-x: auto; }
</style></head>
<body>
<h1>Campaign <code>%(name)s</code></h1>
<p>%(description)s</p>
<p>%(nruns)d runs in <code>campaign.sqlite</code> (all of them in <code>runs.csv</code>); base deployment
<code>%(base)s</code>; campaign file hash <code>%(hash)s</code>.</p>
<h2>Outcomes per variant</h2>%(counts)s
<h2>Verdicts over %(x)s and %(y)s</h2>
<p>Each cell shows the worst verdict of its runs (over the other axes and repeats): a held cell is green,
darker for a lower worst max |chi_1|/mu (the number in it); a violated one orange, with its ratio; a diverged
one red and hatched, marked <i>div</i>; a failed, timed-out or crashed one grey, marked <i>fail</i>. A diverged
run stops soon after it leaves the funnel, so its own ratio is close to 1: the verdict tells it apart. The black
line is the edge of the region where every run held.</p>
%(maps)s
<h2>The held regions, all variants</h2>%(boundary)s
<h2>Recovery after fault onsets</h2>
<p>Per fault window: <i>recovered</i> - the tracking error |e| left the recovery band (the run_metrics
component's <code>recovery_band</code>, 5 mrad by default) and was back within it for good before the next onset;
<i>never left the band</i> - |e| stayed within the band the whole window, so there was nothing to recover from;
<i>not back by the next onset</i> - still outside it when the next window began or the run ended. The median
is over the recovered windows: from the onset until |e| was back for good.</p>
%(recovery)s
<h2>The worst runs</h2>%(worst)s
<h2>The campaign file</h2><pre>%(text)s</pre>
<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  document.body.setAttribute('data-figures', String(imgs.length));
  document.body.setAttribute('data-figures-loaded', String(ok));
});
</script>
</body></html>
""" % {"name": html.escape(campaign.get("name", "")), "description": html.escape(campaign.get("description", "")),
       "nruns": len(runs), "base": html.escape(campaign.get("base", "")), "hash": campaign.get("hash", ""),
       "counts": counts, "x": html.escape(campaign.get("report_x", "")), "y": html.escape(campaign.get("report_y", "")),
       "maps": maps or "<p>(no two axes to map)</p>", "boundary": boundary or "<p>(no contour)</p>",
       "recovery": rec or "<p>(no fault windows)</p>", "worst": worst, "text": html.escape(campaign.get("text", ""))}
    with open(os.path.join(dir_, "summary.md.tmp"), "w") as f:
        f.write(summary_markdown(campaign, runs, axes, variants, verdicts))
    os.replace(os.path.join(dir_, "summary.md.tmp"), os.path.join(dir_, "summary.md"))
    tmp = os.path.join(dir_, "report.html.tmp")
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, os.path.join(dir_, "report.html"))
    print("report: %s" % os.path.join(dir_, "report.html"))


if __name__ == "__main__":
    main()
