"""``python -m validation [--study NAME ...] [--quick]``: run the studies, write reports/validation/."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from sphref.provenance import markdown_table, provenance

from .studies import STUDIES

OUT = Path(__file__).resolve().parent.parent / "reports" / "validation"


def write(name: str, res: dict, out: Path) -> None:
    prov = provenance()
    res["table"].to_csv(out / f"{name}.csv", index=False)
    text = [f"# Validation: {name}", "",
            f"*commit* {prov['commit']} · {prov['date']} · numpy {prov['numpy']}, numba {prov['numba']}",
            "", f"**Requirement.** {res['requirement']}", "",
            f"**Conditions.** {res['conditions']}", "", f"**Verdict.** {res['verdict']}", "",
            markdown_table(res["table"], 4), ""] + [f"![{f}]({f})" for f in res["figures"]] + [""]
    (out / f"{name}.md").write_text("\n".join(text))
    (out / f"{name}.json").write_text(json.dumps({"study": name, "verdict": res["verdict"],
                                                  "requirement": res["requirement"], **prov},
                                                 indent=1))


def summary(out: Path) -> None:
    rows = []
    for f in sorted(out.glob("*.json")):
        d = json.loads(f.read_text())
        rows.append(f"| [{d['study']}]({d['study']}.md) | {d['verdict']} | {d['requirement']} | "
                    f"{d['commit']} |")
    (out / "README.md").write_text("\n".join(
        ["# Validation summary", "", "Written by `make validate` (`python -m validation`).", "",
         "| study | verdict | requirement | commit |", "|---|---|---|---|"] + rows + [""]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation", description=__doc__)
    ap.add_argument("--study", action="append", choices=sorted(STUDIES))
    ap.add_argument("--quick", action="store_true", help="fewer amplitudes and resolutions")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in args.study or list(STUDIES):
        print(f"validation: {name} ...", flush=True)
        res = STUDIES[name](args.quick, out)
        write(name, res, out)
        print(f"validation: {name}: {res['verdict']}", flush=True)
    summary(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
