"""The study as data: its file (TOML) read and checked into a ``Study``, its runs and their
identity (``settings_hash``)."""
from __future__ import annotations

import hashlib
import itertools
import json
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..verdict import Check, Measured, bound
from .measures import measure


@dataclass(frozen=True)
class Requirement:
    """A ``[[check]]`` of the study file: ``measure`` at most (or at least) a value on every row
    selected by ``where`` (axis values), or every such run ending in ``outcome``, with its
    reason.  It is judged as a check of ``sphref.verdict`` (``as_check``)."""

    measure: str
    reason: str
    at_most: float | None = None
    at_least: float | None = None
    where: dict = field(default_factory=dict)
    outcome: str | None = None      # instead of a measure: every selected run ends so

    def as_check(self) -> Check:
        what = (f"runs {self.outcome}" if self.outcome is not None else self.measure) + \
            (f" where {self.where}" if self.where else "")
        return Check(what, self.test, self.reason)

    def test(self, table) -> Measured:
        rows = table
        for k, v in self.where.items():
            rows = rows[rows[k] == v]
        if rows.empty:
            return Measured(False, f"no run matches {self.where}")
        if self.outcome is not None:
            bad = rows[rows["outcome"] != self.outcome]
            return Measured(bad.empty, f"{len(rows) - len(bad)} of {len(rows)} runs "
                                       f"{self.outcome}")
        return bound(rows[self.measure], self.at_most, self.at_least)


@dataclass(frozen=True)
class Run:
    index: int
    axes: dict          # the axis values of this run
    settings: dict      # fixed + axes (what build_scene receives)
    resolved: dict      # every declared setting of the scene
    hash: str


@dataclass(frozen=True)
class Study:
    name: str
    title: str
    scene: str
    fixed: dict
    axes: dict
    measures: tuple
    out: Path
    report: dict = field(default_factory=dict)
    checks: tuple = ()
    about: str = ""
    skip: tuple = ()    # partial axis assignments whose combinations are left out
    pareto: dict = field(default_factory=dict)   # error, cost, resolution, levels

    def runs(self) -> list[Run]:
        """The sweep: every combination of the axes, in the order the file lists them, less
        those a ``[[skip]]`` entry matches (e.g. the seeds of an unperturbed run)."""
        spec = scene_spec(self.scene)
        names = list(self.axes)
        out = []
        for i, values in enumerate(itertools.product(*(self.axes[n] for n in names))):
            axes = dict(zip(names, values))
            if any(all(axes.get(k) == v for k, v in sk.items()) for sk in self.skip):
                continue
            settings = {"threads": 1, **self.fixed, **axes}
            resolved = spec.resolve(settings)
            out.append(Run(i, axes, settings, resolved, settings_hash(self.scene, resolved)))
        return out

    @property
    def table_path(self) -> Path:
        return self.out / f"{self.name}.csv"


NAME = re.compile(r"[A-Za-z0-9_-]+")   # a study's name: it names files, no path in it


def scene_spec(scene: str):
    from ..scenes import SCENES
    if scene not in SCENES:
        raise ValueError(f"study scene {scene!r} is unknown; allowed: {', '.join(sorted(SCENES))}")
    return SCENES[scene]


# Settings added after study rows were first stored, with the value that gives the behaviour of
# a row stored before they existed (an absent setting reads as it).
STORED_BEFORE = {"settle": 0.0, "cylinder_fill_mass": "lattice", "cylinder_carry_depth": 2.0,
                 "cylinder_slip": "auto", "probes": (), "stabilisation": "auto"}


def run_identity(resolved: dict) -> dict:
    """The settings that decide what a study's run computes: ``auto`` resolved to what it means
    for this run (``viscosity``, ``density_filter``, ``shifting`` by ``stabilisation``,
    ``cylinder_slip``: under the paper's scheme a run is inviscid and unshifted under ``auto``
    as under ``none``), settings that do nothing in this run left out (``stabilisation`` once
    resolved, the cylinder's without a cylinder, ``alpha`` without Monaghan's viscosity, ``mu``
    without any, the shifting's settings without shifting, ``settle_tau`` without settling,
    the carry depth without carried sampling), and a setting a stored row lacks read as
    ``STORED_BEFORE``.  Adding a setting whose default keeps the old behaviour, or spelling a
    default differently, keeps a run's identity; changing what a run computes changes it."""
    from ..io import AUTO_WAS, identity
    from ..scene import AUTO, cylinder_no_slip, resolve_filters, resolve_viscosity
    p = {**STORED_BEFORE, **resolved}
    p.update({k: AUTO for k, zero in AUTO_WAS.items()       # auto's old spelling, 0, is auto
              if k in p and not isinstance(p[k], str) and p[k] == zero})
    has_cylinder = p.get("cylinder", "none") != "none"
    if "viscosity" in p:
        p["viscosity"], p["alpha"] = resolve_viscosity(p, has_cylinder)
    if "density_filter" in p or "shifting" in p:
        p["density_filter"], p["shifting"] = resolve_filters(p, has_cylinder)
    if has_cylinder:
        p["cylinder_slip"] = "no" if cylinder_no_slip(p) else "free"
    inert = {k for k in p if k.startswith("cylinder_")} if not has_cylinder else set()
    inert.add("stabilisation")                  # resolved into the three terms above
    if p.get("shifting") == "none":
        inert |= {"shifting_a", "shifting_region", "shifting_surface"}
    if p.get("viscosity") != "monaghan1992":
        inert.add("alpha")
    if p.get("viscosity") == "none":
        inert |= {"mu", "cylinder_slip"}
    if float(p.get("settle", 0.0)) == 0.0:
        inert.add("settle_tau")
    if p.get("cylinder_sampling") != "carried":
        inert.add("cylinder_carry_depth")
    kept = {k: v for k, v in p.items() if k not in inert}
    return identity({k: list(v) if isinstance(v, tuple) else v for k, v in kept.items()})


def settings_hash(scene: str, resolved: dict) -> str:
    """The identity of a run (``run_identity``) with its scene, hashed."""
    text = json.dumps({"scene": scene, "settings": run_identity(resolved)}, sort_keys=True,
                      default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def load_study(path: Path, out: Path | None = None) -> Study:
    """Read and check a study file; a bad key, axis, measure or check is a clear error."""
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"study file {path} is missing") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"study file {path} is not valid TOML: {err}") from None
    unknown = sorted(set(doc) - {"study", "fixed", "axes", "report", "check", "skip", "pareto"})
    if unknown:
        raise ValueError(f"study file {path}: unknown table {unknown[0]!r}; allowed: study, "
                         f"fixed, axes, report, check, skip, pareto")
    head = doc.get("study", {})
    for key in ("name", "scene", "measures"):
        if key not in head:
            raise ValueError(f"study file {path}: [study] needs {key!r}")
    unknown = sorted(set(head) - {"name", "title", "scene", "measures", "out", "about"})
    if unknown:
        raise ValueError(f"study file {path}: [study] key {unknown[0]!r} is unknown; allowed: "
                         f"name, title, scene, measures, out, about")
    if not isinstance(head["name"], str) or not NAME.fullmatch(head["name"]):
        raise ValueError(f"study file {path}: [study] name = {head['name']!r} must be letters, "
                         f"digits, '_' and '-' (it names the study's files in its out folder)")
    spec = scene_spec(head["scene"])
    declared = spec.all_params()
    axes = doc.get("axes", {})
    for name, values in {**doc.get("fixed", {}), **axes}.items():
        if name not in declared:
            raise ValueError(f"study file {path}: {name!r} is not a setting of scene "
                             f"{head['scene']!r}; its settings: {', '.join(sorted(declared))}")
    for name, values in axes.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"study file {path}: axis {name!r} must be a non-empty list")
    measures = tuple(head["measures"])
    for m in measures:
        try:
            measure(m)
        except ValueError as err:
            raise ValueError(f"study file {path}: {err}") from None
    checks = []
    allowed = set(Requirement.__dataclass_fields__)
    for c in doc.get("check", []):
        bad = sorted(set(c) - allowed)
        if bad or "measure" not in c or "reason" not in c:
            raise ValueError(f"study file {path}: a [[check]] needs measure and reason and may "
                             f"have at_most, at_least, where, outcome"
                             + (f"; {bad[0]!r} is unknown" if bad else ""))
        check = Requirement(**c)
        if check.outcome is None and check.measure not in measures:
            raise ValueError(f"study file {path}: check on {check.measure!r}, which is not "
                             f"among the study's measures")
        if not isinstance(check.where, dict) or any(k not in axes for k in check.where):
            raise ValueError(f"study file {path}: [[check]] on {check.measure!r}: where = "
                             f"{check.where!r} must be a table of axis values; axes: "
                             f"{', '.join(axes)}")
        checks.append(check)
    skip = tuple(doc.get("skip", []))
    for sk in skip:
        bad = [k for k in sk if k not in axes or sk[k] not in axes[k]]
        if bad:
            raise ValueError(f"study file {path}: [[skip]] names {bad[0]}={sk[bad[0]]!r}, which "
                             f"is not a value of an axis; axes: {axes}")
    report = doc.get("report", {})
    on_axes, of_measures = (("x", "y", "hue"), ("value",)) if report.get("kind") == "map" \
        else (("x", "hue"), ("y",))            # a stability map: two axes, a measure per cell
    for key in on_axes:
        if key in report and report[key] not in axes:
            raise ValueError(f"study file {path}: [report] {key} = {report[key]!r} must be an "
                             f"axis: {', '.join(axes)}")
    for key in of_measures:
        if key in report and report[key] not in measures:
            raise ValueError(f"study file {path}: [report] {key} = {report[key]!r} must be one "
                             f"of the study's measures: {', '.join(measures)}")
    pareto = _check_pareto(path, doc.get("pareto", {}), measures, axes)
    where = Path(out) if out is not None else Path(head.get("out", "reports/studies"))
    study = Study(head["name"], head.get("title", head["name"]), head["scene"],
                  doc.get("fixed", {}), axes, measures, where, report, tuple(checks),
                  head.get("about", ""), skip, pareto)
    study.runs()            # every combination must be a valid setting: checked now, not later
    return study


def _check_pareto(path: Path, pareto: dict, measures: tuple, axes: dict) -> dict:
    """The ``[pareto]`` table with its defaults; a bad key or name is a clear error."""
    if not pareto:
        return {}
    unknown = sorted(set(pareto) - {"error", "cost", "resolution", "levels"})
    if unknown:
        raise ValueError(f"study file {path}: [pareto] key {unknown[0]!r} is unknown; allowed: "
                         f"error, cost, resolution, levels")
    out = {"cost": "wall_s", "resolution": None, "levels": [], **pareto}
    if out.get("error") not in measures:
        raise ValueError(f"study file {path}: [pareto] error = {out.get('error')!r} must be one "
                         f"of the study's measures: {', '.join(measures)}")
    if out["cost"] not in ("wall_s", "cpu_s", *measures):
        raise ValueError(f"study file {path}: [pareto] cost = {out['cost']!r} must be wall_s, "
                         f"cpu_s or one of the study's measures")
    if out["resolution"] is not None and out["resolution"] not in axes:
        raise ValueError(f"study file {path}: [pareto] resolution = {out['resolution']!r} is not "
                         f"an axis; axes: {', '.join(axes)}")
    return out


