"""Regression against a committed baseline (kept apart from accuracy, STYLE.md).

The quick tier's error metrics are compared row by row with ``reports/baseline/<case>.csv``.
A metric *worsens* when ``new > old (1 + RTOL) + ATOL``; any worsened metric fails the
comparison.  ``RTOL`` is tight because the runs are deterministic (same input, same bits);
``ATOL`` sits above round-off so that metrics at machine precision (an exact reproduction)
do not fail on a last-bit change between CPUs or library versions.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

RTOL = 1e-6
ATOL = 1e-12
BASELINE = Path(__file__).resolve().parent.parent / "reports" / "baseline"


@dataclass
class Comparison:
    moved: pd.DataFrame      # every metric that changed beyond round-off
    worsened: pd.DataFrame   # the subset that grew beyond the tolerance
    missing: list[str]       # baseline rows the new run did not produce

    @property
    def ok(self) -> bool:
        return self.worsened.empty and not self.missing


def key_columns(df: pd.DataFrame) -> list[str]:
    return ["method"] + [c for c in df.columns if c.startswith("v_")] + ["resolution"]


def metric_columns(df: pd.DataFrame, metrics) -> list[str]:
    return [m for m in metrics if m in df.columns]


def compare(new: pd.DataFrame, old: pd.DataFrame, metrics, rtol: float = RTOL,
            atol: float = ATOL) -> Comparison:
    """Compare the metrics of two tables of the same case, row by row on the key columns."""
    keys = key_columns(old)
    cols = metric_columns(old, metrics)
    as_key = lambda d: d[keys].astype(str).agg("|".join, axis=1)  # noqa: E731
    old = old.assign(_key=as_key(old)).set_index("_key")
    new = new.assign(_key=as_key(new)).set_index("_key")
    missing = [k for k in old.index if k not in new.index]
    common = [k for k in old.index if k in new.index]
    rows = []
    for k in common:
        for c in cols:
            a, b = float(old.at[k, c]), float(new.at[k, c])
            if np.isnan(a) and np.isnan(b):
                continue
            moved = not np.isclose(a, b, rtol=rtol, atol=atol) or (np.isnan(a) != np.isnan(b))
            if moved:
                worse = bool(np.isnan(b) or b > a * (1.0 + rtol) + atol)
                rows.append({"row": k, "metric": c, "baseline": a, "now": b,
                             "relative change": (b - a) / abs(a) if a else np.inf,
                             "worse": worse})
    moved = pd.DataFrame(rows, columns=["row", "metric", "baseline", "now", "relative change", "worse"])
    return Comparison(moved, moved[moved["worse"]] if not moved.empty else moved, missing)


def markdown(name: str, cmp: Comparison) -> str:
    """A short markdown report of what moved and by how much."""
    head = f"### regression `{name}`: {'OK' if cmp.ok else 'FAILED'}"
    lines = [head, ""]
    if cmp.missing:
        lines.append(f"- {len(cmp.missing)} baseline rows missing, e.g. `{cmp.missing[0]}`")
    if cmp.moved.empty:
        lines.append(f"- no metric moved beyond rtol={RTOL:g}, atol={ATOL:g}")
    else:
        n_w = int(cmp.moved["worse"].sum())
        lines.append(f"- {len(cmp.moved)} metrics moved, {n_w} worse "
                     f"(tolerance: new > old (1 + {RTOL:g}) + {ATOL:g})")
        show = cmp.moved.sort_values("worse", ascending=False).head(12)
        lines.append("")
        lines.append("| row | metric | baseline | now | rel. change | worse |")
        lines.append("|---|---|---|---|---|---|")
        for r in show.itertuples(index=False):
            lines.append(f"| {r.row} | {r.metric} | {r.baseline:.4g} | {r.now:.4g} | "
                         f"{r[4]:+.3g} | {'yes' if r.worse else 'no'} |")
    return "\n".join(lines) + "\n"


def write_baseline(name: str, table: pd.DataFrame, metrics, meta: dict,
                   where: Path = BASELINE) -> Path:
    where.mkdir(parents=True, exist_ok=True)
    cols = key_columns(table) + metric_columns(table, metrics)
    table[cols].to_csv(where / f"{name}.csv", index=False)
    (where / f"{name}.json").write_text(json.dumps(meta, indent=1))
    return where / f"{name}.csv"


def load_baseline(name: str, where: Path = BASELINE) -> pd.DataFrame | None:
    path = where / f"{name}.csv"
    return pd.read_csv(path) if path.exists() else None
