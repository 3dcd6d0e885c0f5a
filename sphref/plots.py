"""Figures of a run directory: particles coloured by speed at the snapshots, and the series."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import io


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_snapshots(run_dir: Path, max_panels: int = 6) -> Path | None:
    """Particle positions coloured by the dimensionless speed |v| / |v|_max (eq. 56)."""
    run_dir = Path(run_dir)
    index = run_dir / io.SNAPSHOT_DIR / "index.csv"
    if not index.exists():
        return None
    snaps = pd.read_csv(index)
    snaps = snaps[snaps["file"] != "last_good"].drop_duplicates("file", keep="last")
    pick = np.unique(np.linspace(0, len(snaps) - 1, min(max_panels, len(snaps))).round().astype(int))
    plt = _plt()
    ncol = min(3, pick.size)
    nrow = int(np.ceil(pick.size / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5 * ncol, 3.6 * nrow), squeeze=False)
    data = [np.load(run_dir / io.SNAPSHOT_DIR / f"{snaps.iloc[i]['file']}.npz") for i in pick]
    xs = np.concatenate([d["x"] for d in data])
    ys = np.concatenate([d["y"] for d in data])
    for ax, d in zip(axes.ravel(), data):
        speed = np.hypot(d["u"], d["v"])
        vmax = speed.max() if speed.max() > 0 else 1.0
        sc = ax.scatter(d["x"], d["y"], c=speed / vmax, s=2, cmap="viridis", vmin=0, vmax=1,
                        linewidths=0)
        ax.set_title(f"t = {float(d['t']):.3f} s, |v|max = {vmax:.3g} m/s", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(xs.min(), xs.max())
        ax.set_ylim(ys.min(), ys.max())
    for ax in axes.ravel()[pick.size:]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.8, label="|v| / |v|max (eq. 56)")
    path = run_dir / "snapshots.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_series(run_dir: Path) -> Path | None:
    """Every column of series.csv against time."""
    run_dir = Path(run_dir)
    path = run_dir / io.SERIES_FILE
    if not path.exists():
        return None
    s = pd.read_csv(path)
    cols = [c for c in s.columns if c not in ("t", "step")]
    plt = _plt()
    ncol = 3
    nrow = int(np.ceil(len(cols) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(13, 2.6 * nrow), squeeze=False, sharex=True)
    for ax, c in zip(axes.ravel(), cols):
        ax.plot(s["t"], s[c], lw=1)
        ax.set_title(c, fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[len(cols):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    out = run_dir / "series.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_run(run_dir: Path) -> list[Path]:
    return [p for p in (plot_snapshots(run_dir), plot_series(run_dir)) if p]
