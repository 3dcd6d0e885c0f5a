"""docs/equations.md stays honest: each function it names exists and names its equation."""
import importlib
import re
from pathlib import Path

DOC = Path(__file__).resolve().parent.parent / "docs" / "equations.md"


def rows():
    for line in DOC.read_text().splitlines():
        if not line.startswith("| (") or "|---" in line:
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        eqs = re.findall(r"\((\d+)\)", cells[0])
        funcs = re.findall(r"`(sphref\.[\w.]+)", cells[2])
        yield eqs, funcs, re.findall(r"`(\w+)`", cells[2])


def test_every_listed_function_names_its_equation():
    seen = 0
    for eqs, funcs, extra in rows():
        assert funcs, eqs
        for dotted in funcs:
            mod, name = dotted.rsplit(".", 1)
            obj = getattr(importlib.import_module(mod), name)
            doc = (obj.__doc__ or "").lower()
            assert any(f"eq. ({e})" in doc for e in eqs), (dotted, eqs)
            seen += 1
        module = importlib.import_module(funcs[0].rsplit(".", 1)[0])
        for name in extra:
            if name.isidentifier() and hasattr(module, name):
                assert getattr(module, name).__doc__, name
    assert seen >= 11
