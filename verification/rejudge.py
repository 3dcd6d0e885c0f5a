"""``python -m verification.rejudge CASE FOLDER TIER [WHY]``: judge a case again from its
stored table.

For a change of expectations only (no metric moved): the table written by the run is read
back, the case's current expectations, verdicts and findings are applied, and the report is
rewritten; the figures the run made are kept.  The report says it was re-judged.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from .cases import CASES
from .harness import Result, _prefixed, judge
from .report import write_case, write_summary


def rejudge(name: str, folder: Path, tier: str,
            why: str = "expectations changed, no metric re-measured") -> Result:
    case = CASES[name]
    table = pd.read_csv(Path(folder) / f"{name}.csv")
    verdicts, checks = judge(table, _prefixed(case))
    findings = case.findings(table) if case.findings else []
    findings.append(f"Re-judged from the stored table of the run ({why}): "
                    f"`python -m verification.rejudge`.")
    res = Result(case, tier, table, verdicts, checks, findings)
    write_case(res, folder)
    return res


if __name__ == "__main__":
    name, folder, tier = sys.argv[1], Path(sys.argv[2]), sys.argv[3]
    res = rejudge(name, folder, tier, *sys.argv[4:5])
    write_summary(folder)
    print(f"{name} [{tier}] re-judged: " + ", ".join(f"{m}: {v}" for m, v in res.verdicts.items()))
