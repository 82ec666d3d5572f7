"""Plots and tables of a sweep's results (sil/sweep_run.py): each metric ratio (controlled /
passive on the same car and road) against each axis, the CDF of the W_k ratio per design, the
worst-case table (worst.md, and index.html with all of it)."""

from __future__ import annotations

import html
import math
from pathlib import Path

import numpy as np
from ..models import metric_table as T


def _finite(v):
    return v is not None and isinstance(v, (int, float)) and math.isfinite(v)


PAST_LABEL = "past the bump stop"


def ratio_keys(rows):
    keys = sorted({k for r in rows for k in r if k.startswith("ratio_")})
    return ["wk_ratio"] + keys if any("wk_ratio" in r for r in rows) else keys


def sweep_plots(rows, sweep, summary, out: Path) -> list:
    """Write the PNGs, worst.md and index.html into out/; returns their names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    design_rows = [r for r in rows if r["role"] == "design" and r["status"] == "ok"]
    designs = [d.run for d in sweep.designs]
    axes = list(sweep.axes)
    written = []
    colors = {d: f"C{i}" for i, d in enumerate(designs)}
    for key in ratio_keys(design_rows):
        n = len(axes)
        ncol = min(4, n)
        nrow = math.ceil(n / ncol)
        fig, axs = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.8 * nrow), squeeze=False)
        for i, a in enumerate(axes):
            ax = axs[i // ncol][i % ncol]
            for d in designs:
                pts = [(r[a], r[key]) for r in design_rows if r["run"] == d and _finite(r.get(key))]
                if not pts:
                    continue
                xs, ys = zip(*pts)
                if isinstance(xs[0], str):
                    cats = sorted(set(xs))
                    pos = {c: j for j, c in enumerate(cats)}
                    jitter = (np.arange(len(xs)) % 7 - 3) * 0.04
                    ax.plot(
                        [pos[x] + jitter[j] for j, x in enumerate(xs)],
                        ys,
                        ".",
                        ms=2,
                        alpha=0.5,
                        color=colors[d],
                        label=d,
                        rasterized=True,
                    )
                    ax.set_xticks(range(len(cats)), cats)
                else:
                    ax.plot(xs, ys, ".", ms=2, alpha=0.5, color=colors[d], label=d, rasterized=True)
            past = [
                (r[a], r[key])
                for r in design_rows
                if r.get("past_bump_stop") and _finite(r.get(key)) and not isinstance(r[a], str)
            ]
            if past:  # the points past the bump stop, over the cloud (a categorical axis: the table says)
                ax.plot(*zip(*past), "x", ms=5, mew=1.2, color="#d62728", label=PAST_LABEL, zorder=5)
            ax.axhline(1.0, color="k", lw=0.6, ls="--")
            ax.set_xlabel(a, fontsize=8)
            ax.tick_params(labelsize=7)
            if i % ncol == 0:
                ax.set_ylabel(key, fontsize=8)
        for j in range(n, nrow * ncol):
            axs[j // ncol][j % ncol].axis("off")
        if len(designs) > 1 or any(r.get("past_bump_stop") for r in design_rows):
            axs[0][0].legend(fontsize=6, markerscale=2)
        fig.suptitle(f"{sweep.name}: {key} (controlled / passive, same car and road) vs each axis", fontsize=10)
        h = 2.8 * nrow  # [in]: room for the title (0.4 in) and the last row's axis labels (0.5 in)
        fig.subplots_adjust(
            left=0.07, right=0.99, bottom=0.5 / h, top=1 - 0.4 / h, wspace=0.25, hspace=0.45
        )  # fixed: tight_layout costs seconds per figure
        name = f"{key}_vs_axes.png"
        fig.savefig(out / name, dpi=90)
        plt.close(fig)
        written.append(name)
    fig, ax = plt.subplots(figsize=(6, 4))
    for d in designs:
        v = np.sort([r["wk_ratio"] for r in design_rows if r["run"] == d and _finite(r.get("wk_ratio"))])
        if v.size:
            ax.step(v, np.arange(1, v.size + 1) / v.size, where="post", label=f"{d} (n={v.size})", color=colors[d])
    ax.axvline(1.0, color="k", lw=0.6, ls="--")
    ax.set_xlabel("W_k RMS ratio, controlled / passive")
    ax.set_ylabel("fraction of points <= x")
    ax.set_title(f"{sweep.name}: distribution of the W_k ratio per design")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "wk_ratio_cdf.png", dpi=100)
    plt.close(fig)
    written.append("wk_ratio_cdf.png")
    md, table = worst_table(summary, axes)
    (out / "worst.md").write_text(md + past_markdown(summary))
    written.append("worst.md")
    bound_html = ""
    if summary.get("bound"):
        from .sweep_bound import bound_table

        bmd, bht = bound_table(summary["bound"])
        (out / "bound.md").write_text(bmd)
        written.append("bound.md")
        bound_html = (
            "<h2>Comfort against the bound</h2><p>W_k ratio (controlled / passive, same car and road) over the "
            "road seeds with its 95 % Student-t interval, the full-information comfort bound of the design's "
            "preview time (<code>damperctl bound</code>) and the % of the way from passive to it.</p>" + bht
        )
    page = [
        "<!doctype html><meta charset='utf-8'><title>sweep " + html.escape(sweep.name) + "</title>"
        "<style>tr.past td{background:#fdecea;color:#b00}</style>",
        f"<h1>sweep {html.escape(sweep.name)}</h1><p>{html.escape(sweep.description)}</p>",
        f"<p>{summary['points']} points ({summary['ok']} ok, {summary['failed']} failed), {summary['runs']} runs, "
        f"{summary['workers']} workers ({html.escape(str(summary['cluster']))})</p>",
        bound_html,
        "<h2>Worst points by W_k ratio</h2>",
        table,
        past_html(summary),
        "<h2>W_k ratio distribution</h2><img src='wk_ratio_cdf.png'>",
    ]
    page += [
        f"<h2>{html.escape(n[: -len('_vs_axes.png')])}</h2><img src='{n}'>"
        for n in written
        if n.endswith("_vs_axes.png")
    ]
    (out / "index.html").write_text("\n".join(page) + "\n")
    written.append("index.html")
    return written


def _stop_text(w) -> str:
    """The bump-stop cell of a worst point: 'PAST' when its peak travel exceeds the stop."""
    if "past_bump_stop" not in w:
        return "-"
    return "PAST" if w["past_bump_stop"] else "ok"


def past_markdown(summary) -> str:
    """Every run past the bump stop (summary["bump_stop"]), as markdown."""
    b = summary.get("bump_stop") or {}
    if not b.get("runs_checked"):
        return "\nBump stops: the plants of this sweep declare none (no travel_stop parameter).\n"
    lines = [
        "",
        f"Past the bump stop: {b['runs_past']} of {b['runs_checked']} runs, "
        f"{len(b['points_past'])} points (peak suspension travel over the plant's travel_stop).",
    ]
    if b["past"]:
        lines += ["", "| point | run | role | peak travel [mm] |", "|---|---|---|---|"]
        lines += [f"| {p['point']} | {p['run']} | {p['role']} | {1e3 * p['peak_travel_m']:.1f} |" for p in b["past"]]
    return "\n".join(lines) + "\n"


def past_html(summary) -> str:
    """Every run past the bump stop (summary["bump_stop"]), as an HTML section."""
    b = summary.get("bump_stop") or {}
    if not b.get("runs_checked"):
        return "<h2>Bump stops</h2><p>The plants of this sweep declare none (no travel_stop parameter).</p>"
    out = [
        f"<h2 id='past-bump-stop'>Past the bump stop: {b['runs_past']} of {b['runs_checked']} runs, "
        f"{len(b['points_past'])} points</h2>",
        "<p>Peak suspension travel over the plant's bump stop (its travel_stop parameter); in the plots "
        f"below: red crosses ({PAST_LABEL}).</p>",
    ]
    if b["past"]:
        out.append(
            "<table border=1 cellspacing=0 cellpadding=3 class='past-bump-stop'><tr><th>point</th><th>run</th>"
            "<th>role</th><th>peak travel [mm]</th></tr>"
        )
        out += [
            f"<tr class='past'><td>{p['point']}</td><td>{html.escape(str(p['run']))}</td>"
            f"<td>{html.escape(str(p['role']))}</td><td>{1e3 * p['peak_travel_m']:.1f}</td></tr>"
            for p in b["past"]
        ]
        out.append("</table>")
    return "\n".join(out)


def worst_table(summary, axes):
    """(markdown, html) of the worst points: ratios, peak travel and the bump-stop flag,
    parameters, rerun command."""
    head = ["point", "design", "W_k ratio", "travel ratio", "tyre ratio", "peak travel [mm]", "bump stop", *axes]
    lines, cells = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)], []
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    for w in summary["worst"]:
        rt = w["ratios"]
        travel = max((v for k, v in rt.items() if T.is_column_of(k, "susp_travel_rms")), default=float("nan"))
        tyre = max((v for k, v in rt.items() if T.is_column_of(k, "tyre_load_rms_ratio")), default=float("nan"))
        peak = 1e3 * w["peak_travel_m"] if "peak_travel_m" in w else float("nan")
        row = [
            w["point"],
            w["design"],
            w["wk_ratio"],
            travel,
            tyre,
            peak,
            _stop_text(w),
            *(w["params"][a] for a in axes),
        ]
        cells.append(row)
        lines.append("| " + " | ".join(fmt(c) for c in row) + " |")
    lines.append("")
    lines += [f"- point {w['point']} ({w['design']}): `{w['rerun']}` then `{w['report']}`" for w in summary["worst"]]
    tab = [
        "<table border=1 cellspacing=0 cellpadding=3><tr>"
        + "".join(f"<th>{html.escape(h)}</th>" for h in head)
        + "<th>rerun over LCM</th></tr>"
    ]
    for w, row in zip(summary["worst"], cells):
        tab.append(
            ("<tr class='past'>" if w.get("past_bump_stop") else "<tr>")
            + "".join(f"<td>{html.escape(fmt(c))}</td>" for c in row)
            + f"<td><code>{html.escape(w['rerun'])}</code></td></tr>"
        )
    tab.append("</table>")
    return "\n".join(lines) + "\n", "\n".join(tab)
