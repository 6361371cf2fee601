#!/usr/bin/python3
"""The report of a campaign: DIR/report.html (self-contained, figures
embedded), DIR/runs.csv and DIR/summary.md (the outcome counts and, per
variant, how many runs held in each cell of the report's axes, as Markdown
tables), from DIR/campaign.sqlite.

Usage: scripts/campaign_report.py DIR      (what `sbw report DIR` runs)

The page has: the campaign; the outcome counts per variant; per variant a
heat map of the worst max |chi_1|/mu over the report's two axes (x, y of the
campaign file; worst over the other axes and repeats), with the bound's
contour |chi_1|/mu = 1; the bound's contours of all variants in one plot;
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
    db = sqlite3.connect(os.path.join(dir_, "campaign.sqlite"))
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


def heatmaps(campaign, runs, axes):
    """Per variant: the worst ratio over (x, y), and the bound's contour."""
    xname, yname = campaign.get("report_x", ""), campaign.get("report_y", "")
    col = {a["name"]: a["column"] for a in axes}
    if xname not in col or yname not in col:
        return "", ""
    xs = sorted({r[col[xname]] for r in runs if r[col[xname]] is not None})
    ys = sorted({r[col[yname]] for r in runs if r[col[yname]] is not None})
    variants = json.loads(campaign["variants"])
    grid_like = len(xs) * len(ys) <= len([r for r in runs if not r["golden"]]) and len(xs) <= 60 and len(ys) <= 60
    parts, curves = [], []
    cmap = plt.get_cmap("RdYlGn_r")
    norm = colors.Normalize(vmin=0.0, vmax=CLIP)
    for v in variants:
        mine = [r for r in runs if r["variant"] == v and not r["golden"]]
        if not mine:
            continue
        fig, ax = plt.subplots(figsize=(5.2, 4))
        if grid_like:
            z = [[math.nan] * len(xs) for _ in ys]
            for r in mine:
                i, j = ys.index(r[col[yname]]), xs.index(r[col[xname]])
                z[i][j] = max(z[i][j], ratio_of(r)) if not math.isnan(z[i][j]) else ratio_of(r)
            mesh = ax.pcolormesh(edges(xs), edges(ys), z, cmap=cmap, norm=norm, shading="flat")
            if len(xs) <= 12 and len(ys) <= 12:  # small grids: the numbers too
                for i, yv in enumerate(ys):
                    for j, xv in enumerate(xs):
                        if not math.isnan(z[i][j]):
                            ax.text(xv, yv, "%.2f" % z[i][j], ha="center", va="center", fontsize=7)
            if len(xs) > 1 and len(ys) > 1:
                cs = ax.contour(xs, ys, z, levels=[1.0], colors="k", linewidths=1.5)
                curves.append((v, xs, ys, z))
                if cs.allsegs and cs.allsegs[0]:
                    ax.clabel(cs, fmt={1.0: "bound"}, fontsize=8)
        else:
            mesh = ax.scatter([r[col[xname]] for r in mine], [r[col[yname]] for r in mine],
                              c=[ratio_of(r) for r in mine], cmap=cmap, norm=norm, s=18)
        for r in mine:
            if r["verdict"] in ("timeout", "crashed"):
                ax.plot(r[col[xname]], r[col[yname]], "kx", ms=6)
        fig.colorbar(mesh, ax=ax, label="worst max |chi_1|/mu (clipped at %g)" % CLIP)
        ax.set_xlabel(xname)
        ax.set_ylabel(yname)
        ax.set_title("%s: max |chi_1|/mu (>= 1: left the funnel)" % v, fontsize=10)
        parts.append('<figure>%s<figcaption>%s</figcaption></figure>' % (
            figure_html(fig, "heat map " + v), html.escape(v)))
    boundary = ""
    crossing = [c for c in curves if min(min(row) for row in c[3]) < 1.0 <= max(max(row) for row in c[3])]
    if curves and not crossing:
        boundary = "<p>No variant crosses the bound inside the grid: each is inside (or outside) the funnel everywhere.</p>"
    if crossing:
        curves = crossing
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for k, (v, xs_, ys_, z) in enumerate(curves):
            color = plt.get_cmap("tab10")(k % 10)
            cs = ax.contour(xs_, ys_, z, levels=[1.0], colors=[color], linewidths=2)
            ax.plot([], [], color=color, label=v)
        ax.set_xlabel(xname)
        ax.set_ylabel(yname)
        ax.set_title("Where each variant first leaves the funnel (|chi_1|/mu = 1)", fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        boundary = figure_html(fig, "boundary curves")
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
    campaign, runs, windows = load(dir_)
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
<h2>Worst max |chi_1|/mu over %(x)s and %(y)s</h2>
<p>Per cell the worst run over the other axes and repeats; the black line is the bound |chi_1|/mu = 1,
x marks a run that timed out or crashed.</p>
%(maps)s
<h2>The bound, all variants</h2>%(boundary)s
<h2>Recovery after fault onsets</h2>%(recovery)s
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
