"""A sweep's comfort figures beside their bound (issue 23): per design and condition (the point's
axes other than the road seed), the W_k ratio over the road seeds (mean and 95 % Student-t
interval, ``suite_scores.t_interval``: a random road's statistic is judged over seeds), the
full-information comfort bound of the design's preview time (``damperctl bound``,
out/bounds/<model>.json, read by ``summary.bound_ratio``) and the % of the way from passive to that
bound (``summary.pct_of_bound``) per seed, then over seeds. Designs whose scenario case has no
``preview_s`` are measured against the bound without preview. A road the bound does not describe
(another class or speed, the long-wave road) or a missing bound file gives ``bound`` None and no
percentage, never a guessed one."""

from __future__ import annotations

import html
import math
from pathlib import Path

from ..config.root import root
from ..sil import sweep as sw
from .suite_scores import t_interval
from .summary import bound_ratio, pct_of_bound

SEED_AXIS = "road_seed"


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def bound_figures(rows, sweep, out_root: Path | None = None) -> dict:
    """{"bound_file", "interval", "conditions": [axis names], "designs": [{design, controller,
    preview_s, rows: [{condition: {axis: value}, wk_ratio: t_interval, bound, pct_of_bound:
    t_interval, seeds}]}]} of a sweep's rows (sil.sweep.run_points), in design and point order."""
    out_root = Path(out_root) if out_root is not None else root() / "out"
    cond_axes = [a for a in sweep.axes if a != SEED_AXIS]
    res = {
        "bound_dir": str(out_root / "bounds"),
        "interval": "mean over the road seeds +- t(0.975, n-1) s / sqrt(n)",
        "conditions": cond_axes,
        "designs": [],
    }
    ok = [r for r in rows if r["role"] == "design" and r["status"] == sw.STATUS_OK and _finite(r.get("wk_ratio"))]
    for d in sweep.designs:
        groups: dict = {}
        for r in sorted((r for r in ok if r["run"] == d.run), key=lambda r: r["point"]):
            groups.setdefault(tuple(r[a] for a in cond_axes), []).append(r)
        entries = []
        for key, rs in groups.items():
            values = dict(zip(cond_axes, key))
            # the bound of this condition's road (its class and speed where the sweep varies them)
            b = bound_ratio(out_root, d.plant, sw.road_of(sweep.road, values), d.preview_s)
            wk = [r["wk_ratio"] for r in rs]
            entries.append(
                {
                    "condition": values,
                    "seeds": [r.get(SEED_AXIS) for r in rs] if SEED_AXIS in sweep.axes else [],
                    "wk_ratio": t_interval(wk),
                    "bound": b,
                    "pct_of_bound": t_interval([pct_of_bound(x, b) for x in wk]) if b is not None else None,
                }
            )
        res["designs"].append(
            {"design": d.run, "controller": d.controller, "preview_s": d.preview_s or 0.0, "rows": entries}
        )
    return res


def _ci(t: dict | None, fmt: str, scale: float = 1.0) -> str:
    if not t:
        return "-"
    if t["n"] < 2:
        return f"{scale * t['mean']:{fmt}} (n=1)"
    return f"{scale * t['mean']:{fmt}} [{scale * t['lo']:{fmt}}, {scale * t['hi']:{fmt}}]"


def _cond(c: dict) -> str:
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in c.items()) or "-"


def bound_table(fig: dict) -> tuple[str, str]:
    """(markdown, html) of ``bound_figures``: one row per design and condition."""
    head = ["design", "preview [s]", "condition", "seeds", "W_k ratio (95 % CI)", "bound", "% of the way to the bound"]
    body = []
    for d in fig["designs"]:
        for e in d["rows"]:
            body.append(
                [
                    d["design"],
                    f"{d['preview_s']:g}",
                    _cond(e["condition"]),
                    str(e["wk_ratio"].get("n", 0)),
                    _ci(e["wk_ratio"], ".3f"),
                    f"{e['bound']:.3f}" if e["bound"] is not None else "- (no bound)",
                    _ci(e["pct_of_bound"], ".0f") if e["pct_of_bound"] else "-",
                ]
            )
    md = "| " + " | ".join(head) + " |\n|" + "---|" * len(head) + "\n"
    md += "".join("| " + " | ".join(row) + " |\n" for row in body)
    ht = (
        "<table><tr>"
        + "".join(f"<th>{html.escape(h)}</th>" for h in head)
        + "</tr>"
        + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in body)
        + "</table>"
    )
    return md, ht
