"""Where a report came from (commit, date, versions) and the markdown table every report uses.

Shared by the verification reports, the validation studies, the sweeps of ``sphref.study`` and
the benchmarks, so that none of them imports another's report module.
"""
from __future__ import annotations

import datetime as _dt
import platform
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent


def commit_id() -> str:
    """The short commit of the checkout, ``+dirty`` when the code differs from it."""
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "sphref", "verification",
                                "validation"], cwd=ROOT, capture_output=True,
                               text=True).stdout.strip()
        return commit + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def provenance() -> dict:
    """Commit, date and versions for a report header."""
    import numba
    import scipy
    return {
        "commit": commit_id(),
        "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "scipy": scipy.__version__,
        "pandas": pd.__version__,
    }


def provenance_line() -> str:
    p = provenance()
    return (f"Commit `{p['commit']}`, {p['date']}; Python {p['python']}, numpy {p['numpy']}, "
            f"numba {p['numba']}, scipy {p['scipy']}, pandas {p['pandas']}.")


def markdown_table(df: pd.DataFrame, digits: int = 3) -> str:
    """A plain markdown table; floats to ``digits`` significant figures, NaN left blank."""
    def cell(v):
        if isinstance(v, (float, np.floating)):
            return "" if np.isnan(v) else f"{v:.{digits}g}"
        return str(v).replace("|", "\\|")
    head = "| " + " | ".join(str(c) for c in df.columns) + " |"
    sep = "|" + "|".join("---" for _ in df.columns) + "|"
    body = ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join([head, sep] + body)
