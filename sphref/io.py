"""Run outputs: the resolved scene (TOML), the series (CSV), snapshots (npz and VTK), the
checkpoint from which a run resumes, and the run's status."""
from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import tomli_w

from .particles import Fluid

SCENE_FILE = "scene.toml"
SERIES_FILE = "series.csv"
CYLINDER_PRESSURE_FILE = "cylinder_pressure.csv"  # long form: t, step, theta_deg, p
CHECKPOINT_FILE = "checkpoint.npz"
STATUS_FILE = "status.json"
MARKER_FILE = ".sphref-run"   # written first into every run directory
SNAPSHOT_DIR = "snapshots"
FORMAT_VERSION = 1   # of a run directory's files; scene.toml's [sphref] format


def _plain(v):
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


def write_scene(run_dir: Path, scene, declared: dict, resolved: dict) -> None:
    """scene.toml: [parameters] holds only the scene's declared parameters, so that it is a valid
    --config for its own scene (and what resume rebuilds from); values a builder derived from
    them (a dx from D/dx, say) go to [resolved]."""
    params = {k: _plain(v) for k, v in declared.items()}
    derived = {k: _plain(v) for k, v in scene.params.items() if k not in declared}
    doc = {"sphref": software(), "scene": {"name": scene.name}, "parameters": params,
           "resolved": {**{k: _plain(v) for k, v in resolved.items()}, **derived}}
    (run_dir / SCENE_FILE).write_text(tomli_w.dumps(doc))


def software() -> dict:
    """What wrote a run directory: the run directory's format, sphref's version, the commit when
    the package runs from a git checkout, and the versions that decide the bits."""
    import numba

    from .version import __version__
    from .provenance import commit_id
    return {"format": FORMAT_VERSION, "version": __version__, "commit": commit_id(),
            "numpy": np.__version__, "numba": numba.__version__}


def read_scene(run_dir: Path) -> dict:
    path = Path(run_dir) / SCENE_FILE
    try:
        doc = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{run_dir} has no {SCENE_FILE}: not a sphref run directory") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"{path} is damaged ({err})") from None
    if "scene" not in doc or "parameters" not in doc:
        raise ValueError(f"{path} lacks its [scene] or [parameters] table")
    fmt = doc.get("sphref", {}).get("format", FORMAT_VERSION)
    if not isinstance(fmt, int) or fmt > FORMAT_VERSION:
        raise ValueError(f"{path} is of run-directory format {fmt!r}, newer than this sphref "
                         f"reads ({FORMAT_VERSION}); use a newer sphref")
    return doc


def particle_fields(fluid: Fluid, derived: dict) -> dict:
    """A snapshot's fields: the fluid's state and the fields derived from it at the output
    (``RunRecord.derived``: the pressure p, the free-surface flag)."""
    own = {"h": fluid.h} if fluid.h is not None else {}
    if fluid.passive is not None:
        own["passive"] = fluid.passive.astype(np.int8)
    return {"pid": fluid.pid, "x": fluid.x, "y": fluid.y, "u": fluid.u, "v": fluid.v,
            "rho": fluid.rho, "m": fluid.m, **own, **derived}


def body_outlines(scene):
    """The scene's solid boundaries as polylines at time t: ``outlines(t) -> [(name, points)]``
    with points an (n, 2) array [m]: the cylinder's circle, and each straight wall (a moving
    piston where it is at t) as a segment across the scene's extent (its domain where that is
    finite, else the fluid's initial extent and one smoothing length around it)."""
    f = scene.fluid
    pad = scene.kernel.support
    lo_x, hi_x, lo_y, hi_y = scene.domain
    ext = [lo_x if np.isfinite(lo_x) else f.x.min() - pad,
           hi_x if np.isfinite(hi_x) else f.x.max() + pad,
           lo_y if np.isfinite(lo_y) else f.y.min() - pad,
           hi_y if np.isfinite(hi_y) else f.y.max() + pad]
    circle = None
    if scene.cylinder is not None:
        c = scene.cylinder
        theta = np.linspace(0.0, 2.0 * np.pi, 129)
        circle = np.column_stack([c.xc + c.a * np.cos(theta), c.yc + c.a * np.sin(theta)])

    def outlines(t: float) -> list:
        out = [("cylinder", circle)] if circle is not None else []
        for w in scene.walls:
            at = float(w.position(t))
            seg = [[at, ext[2]], [at, ext[3]]] if w.axis == 0 else [[ext[0], at], [ext[1], at]]
            out.append((w.name, np.array(seg, dtype=float)))
        return out
    return outlines


def write_outlines(path: Path, outlines: list) -> None:
    """Polylines as a VTK unstructured grid of line cells (ParaView), with the cell field
    ``body`` numbering them in order; written whole (temporary file and rename)."""
    import meshio
    pts, cells, body = [], [], []
    base = 0
    for k, (_name, xy) in enumerate(outlines):
        n = len(xy)
        pts.append(np.column_stack([xy, np.zeros(n)]))
        cells.append(np.column_stack([np.arange(base, base + n - 1), np.arange(base + 1, base + n)]))
        body.append(np.full(n - 1, k, dtype=np.int64))
        base += n
    if not pts:
        return
    mesh = meshio.Mesh(np.vstack(pts), [("line", np.vstack(cells))],
                       cell_data={"body": [np.concatenate(body)]})
    tmp = path.with_name(path.stem + ".tmp.vtu")
    mesh.write(tmp)
    tmp.replace(path)


PVD_FILE = "snapshots.pvd"


def write_pvd(run_dir: Path) -> None:
    """``snapshots/snapshots.pvd``: ParaView's time series of every snapshot in the index, at
    its physical time, with the boundaries' outlines beside it (part 1) where the run has any."""
    d = Path(run_dir) / SNAPSHOT_DIR
    index = d / "index.csv"
    if not index.exists():
        return
    _, *rows = index.read_text().splitlines()
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    for r in rows:
        t, _step, stem = r.split(",")
        if stem == "last_good":
            continue
        lines.append(f'    <DataSet timestep="{float(t)!r}" part="0" file="{stem}.vtu"/>')
        if (d / f"{stem}_outlines.vtu").exists():
            lines.append(f'    <DataSet timestep="{float(t)!r}" part="1" '
                         f'file="{stem}_outlines.vtu"/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    tmp = d / (PVD_FILE + ".tmp")
    tmp.write_text("\n".join(lines))
    tmp.replace(d / PVD_FILE)


def write_snapshot(run_dir: Path, index: int, t: float, step: int, fluid: Fluid,
                   derived: dict, name: str | None = None, outlines: list | None = None) -> Path:
    """One snapshot as ``.npz`` (every field) and ``.vtu`` (ParaView), the boundaries' outlines
    at t as ``<snapshot>_outlines.vtu``, an index row, and the ParaView time series
    (``write_pvd``)."""
    import meshio
    d = Path(run_dir) / SNAPSHOT_DIR
    d.mkdir(exist_ok=True)
    stem = name or f"snap_{index:05d}"
    fields = particle_fields(fluid, derived)
    tmp = d / f"{stem}.tmp.npz"            # temporary file + rename: never half-written
    np.savez(tmp, t=t, step=step, **fields)
    tmp.replace(d / f"{stem}.npz")
    pts = np.column_stack([fluid.x, fluid.y, np.zeros(fluid.n)])
    data = {k: np.asarray(v, dtype=np.float64) for k, v in fields.items() if k not in ("x", "y")}
    data["velocity"] = np.column_stack([fluid.u, fluid.v, np.zeros(fluid.n)])
    mesh = meshio.Mesh(pts, [("vertex", np.arange(fluid.n).reshape(-1, 1))], point_data=data)
    mesh.write(d / f"{stem}.tmp.vtu")
    (d / f"{stem}.tmp.vtu").replace(d / f"{stem}.vtu")
    if outlines:
        write_outlines(d / f"{stem}_outlines.vtu", outlines)
    index_file = d / "index.csv"
    if not index_file.exists():
        index_file.write_text("t,step,file\n")
    with index_file.open("a") as fh:
        fh.write(f"{t!r},{step},{stem}\n")
    write_pvd(run_dir)
    return d / f"{stem}.npz"


def drop_snapshot_index_after(run_dir: Path, step: int) -> None:
    """Keep the snapshot index's rows up to ``step`` (a resume writes the later ones again),
    rewritten atomically; the rows' text is kept as it was written."""
    path = Path(run_dir) / SNAPSHOT_DIR / "index.csv"
    if not path.exists():
        return
    head, *rows = path.read_text().splitlines(keepends=True)
    kept = [r for r in rows if int(r.split(",")[1]) <= step]
    if len(kept) < len(rows):
        tmp = path.with_suffix(".tmp.csv")
        tmp.write_text(head + "".join(kept))
        tmp.replace(path)
        write_pvd(run_dir)


def write_checkpoint(path: Path, fluid: Fluid, clock: dict) -> None:
    tmp = Path(path).with_suffix(".tmp.npz")
    np.savez(tmp, **fluid.arrays(), **{f"clock_{k}": v for k, v in clock.items()})
    tmp.replace(path)


def read_arrays(path: Path, what: str) -> dict:
    """Every array of an ``.npz`` file; a missing, truncated or corrupted file is a clear error
    (ValueError naming the file and what it is), never a traceback."""
    import zipfile
    try:
        with np.load(path) as z:
            return {k: z[k].copy() for k in z.files}
    except FileNotFoundError:
        raise ValueError(f"{what} {path} is missing") from None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as err:
        raise ValueError(f"{what} {path} is damaged or incomplete ({type(err).__name__}: "
                         f"{err})") from None


def read_snapshot(path: Path) -> dict:
    """A snapshot's fields (x, y, u, v, rho, p, ...) and its t and step."""
    z = read_arrays(path, "snapshot")
    if not {"x", "y", "u", "v", "t"} <= set(z):
        raise ValueError(f"snapshot {path} lacks fields: not a sphref snapshot")
    return z


def read_checkpoint(path: Path) -> tuple[Fluid, dict]:
    """The fluid and clock of a checkpoint; a missing, truncated or corrupted file is a clear
    error (ValueError naming the file), never a traceback."""
    if not Path(path).exists():
        raise ValueError(f"checkpoint {path} is missing: the run wrote none yet")
    try:
        z = read_arrays(path, "checkpoint")
    except ValueError as err:
        raise ValueError(f"{err}; last_good.npz beside it, if there, holds the last good "
                         f"state") from None
    missing = [k for k in ("x", "y", "u", "v", "rho", "m", "pid") if k not in z]
    if missing:
        raise ValueError(f"checkpoint {path} lacks {', '.join(missing)}: not a sphref checkpoint")
    fluid = Fluid(**{k: z[k] for k in ("x", "y", "u", "v", "rho", "m", "pid", "h", "passive")
                     if k in z})
    clock = {k[6:]: (v.item() if v.ndim == 0 else v) for k, v in z.items()
             if k.startswith("clock_")}
    if "t" not in clock or "step" not in clock:
        raise ValueError(f"checkpoint {path} has no clock: not a sphref checkpoint")
    return fluid, clock


# Settings added after runs and studies were first stored, with the value that reproduces what
# was run before they existed: left out of a run's identity (the checkpoint's params hash, a
# study row's hash) while they hold it, so that a stored run still resumes and a stored study
# row is still found.  A new setting whose default keeps the old bits is added here.
LATER_SETTINGS = {"kernel_eval": "exact", "c0_factor": 1.0, "pressure_gradient": "eq51",
                  "probes": (), "shifting_surface": "skip",
                  "wall_repulsion": "none", "wall_repulsion_reach": 0.25,
                  "refine_ratio": 1, "refine_region": (),
                  "refine_coupling": "apr", "refine_motion": "fixed", "stabilisation": "auto"}
# Settings spelt 0 for "automatic" before they took "auto" (sphref.scene.Param.auto): their
# identity keeps the old spelling, so runs and study rows stored then are still found.
AUTO_WAS = {"alpha": 0.0, "c0": 0.0, "dt": 0.0, "threads": 0, "cylinder_layers": 0,
            "d_over_dx": 0, "t_end": 0.0}


def identity(params: dict) -> dict:
    """The settings that identify a run: ``params`` less the LATER_SETTINGS at their old value,
    with ``auto`` spelt as it was stored before (AUTO_WAS); a tuple compares as the list a
    stored row's JSON reads back as."""
    return {k: (AUTO_WAS[k] if v == "auto" and k in AUTO_WAS else v) for k, v in params.items()
            if not (k in LATER_SETTINGS and _plain(v) == _plain(LATER_SETTINGS[k]))}


def params_hash(params: dict) -> str:
    """A hash of a scene's parameters (t_end left out: a resume may extend the run)."""
    import hashlib
    plain = {k: _plain(v) for k, v in sorted(identity(params).items()) if k != "t_end"}
    return hashlib.sha256(json.dumps(plain, sort_keys=True, default=str).encode()).hexdigest()[:16]


def write_status(run_dir: Path, **status) -> None:
    path = Path(run_dir) / STATUS_FILE
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(status, indent=1, default=str))
    tmp.replace(path)


def write_csv(frame, path: Path) -> None:
    """A whole CSV rewritten atomically (temporary file + rename), as a resume does."""
    tmp = Path(path).with_suffix(".tmp.csv")
    frame.to_csv(tmp, index=False, float_format="%.10g")
    tmp.replace(path)


LOCK_FILE = ".lock"


def lock(run_dir: Path):
    """An exclusive lock on the run directory (fcntl), held while a run or resume writes to it;
    released when the returned file is closed or the process ends.  A second process gets a
    clear error naming the live one."""
    return lock_file(Path(run_dir) / LOCK_FILE, f"run directory {run_dir}",
                     "a run or resume still writing to it")


def lock_file(path: Path, what: str, doing: str):
    """An exclusive lock (fcntl) on ``path``, which then holds this process's id; FileExistsError
    naming the process that holds it already (``what`` is in use by it, ``doing``)."""
    import fcntl
    import os
    fh = open(path, "a+")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.seek(0)
        pid = fh.read().strip() or "unknown"
        fh.close()
        raise FileExistsError(f"{what} is in use by process {pid} ({doing}); wait for it or "
                              f"stop it") from None
    fh.seek(0)
    fh.truncate()
    fh.write(str(os.getpid()))
    fh.flush()
    return fh


def read_status(run_dir: Path) -> dict:
    path = Path(run_dir) / STATUS_FILE
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def write_marker(run_dir: Path) -> None:
    (Path(run_dir) / MARKER_FILE).write_text("sphref run directory\n")


def is_run_directory(path: Path) -> bool:
    """A directory sphref made: its marker, or (older runs) scene.toml beside status.json."""
    p = Path(path)
    return (p / MARKER_FILE).is_file() or ((p / SCENE_FILE).is_file() and (p / STATUS_FILE).is_file())


def check_replaceable(path: Path) -> None:
    """Refuse to replace anything but a sphref run directory: never the working directory, one
    of its parents or the home directory, whatever it holds."""
    p = Path(path).resolve()
    cwd, home = Path.cwd().resolve(), Path.home().resolve()
    if p == cwd or p in cwd.parents or p == home or p == Path(p.anchor):
        raise FileExistsError(f"--out {path} is the working directory, one of its parents or the "
                              f"home directory: --force never replaces it")
    if not is_run_directory(p):
        raise FileExistsError(f"--out {path} holds files but is not a sphref run directory (no "
                              f"{MARKER_FILE}, scene.toml or status.json): --force only replaces "
                              f"a run directory; nothing was changed")
