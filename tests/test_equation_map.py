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
        yield eqs, re.findall(r"`(sphref\.[\w.]+)", cells[2])


def resolve(dotted):
    """Import the longest module prefix of ``dotted``, then walk the attributes."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for name in parts[i:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(dotted)


def test_every_listed_function_names_its_equation():
    seen = 0
    for eqs, funcs in rows():
        assert funcs, eqs
        for dotted in funcs:
            obj = resolve(dotted)
            doc = (obj.__doc__ or "").lower()
            assert any(f"eq. ({e})" in doc for e in eqs), (dotted, eqs)
            seen += 1
    assert seen >= 20
