"""``python -m benchmarks.peers --pysph PYTHON``: the dam break of Koshizuka & Oka (1996) in
sphref and in PySPH 1.0b2 (run by its own interpreter), throughput and front error side by side.

Throughput: the same spacing and fluid particle count (about ``--n``), Gaussian kernel with
support 3h, h/dx = 1.3, the same c0 and two force evaluations per step, ``--steps`` steps with
``--threads`` threads (numba / OpenMP), compilation excluded.  Error: the surge front
x_front / a against Koshizuka & Oka's measurements (the digitisation shipped with PySPH,
``pysph.examples.db_exp_data``), RMS over the measured points up to ``--T-end``, at a/``--res``.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from sphref.run import Runner
from sphref.scenes import build_scene

A = 0.146
G = 9.81
HERE = Path(__file__).resolve().parent


def pysph(python: str, dx: float, tf: float, c0: float, threads: int) -> dict:
    env = dict(os.environ, PEER=f"{dx!r} {tf!r} {c0!r} 1.3", OMP_NUM_THREADS=str(threads))
    with tempfile.TemporaryDirectory() as out:
        args = [python, str(HERE / "pysph_dam_break.py"), out] + (["--openmp"] if threads > 1 else [])
        done = subprocess.run(args, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def ko_data(python: str):
    code = ("import json; from pysph.examples.db_exp_data import get_koshizuka_oka_data as f; "
            "t, z = f(); print(json.dumps([list(map(float, t)), list(map(float, z))]))")
    t, z = json.loads(subprocess.run([python, "-c", code], capture_output=True, text=True,
                                     check=True).stdout)
    return np.array(t), np.array(z)


def sphref_run(dx: float, t_end: float, threads: int) -> dict:
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    warm = build_scene("dam_break", {"dx": dx, "t_end": 2e-4, "threads": threads})
    Runner(warm).run(progress=False)
    scene = build_scene("dam_break", {"dx": dx, "t_end": t_end, "threads": threads,
                                      "series_dt": t_end / 200, "output_dt": 10 * t_end})
    t0 = time.perf_counter()
    res = Runner(scene).run(progress=False)
    wall = time.perf_counter() - t0
    return {"n_fluid": scene.fluid.n, "steps": res.step, "wall_s": wall, "c0": scene.c0,
            "front": list(zip(res.series["t"], res.series["front_x"]))}


def front_error(front, t_ko, z_ko, T_end):
    t = np.array([p[0] for p in front]) * math.sqrt(2 * G / A)
    z = np.array([p[1] for p in front]) / A
    sel = t_ko <= T_end
    return float(np.sqrt(np.mean((np.interp(t_ko[sel], t, z) - z_ko[sel]) ** 2)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.peers", description=__doc__)
    ap.add_argument("--pysph", required=True, help="python of the PySPH 1.0b2 environment")
    ap.add_argument("--n", type=int, default=25_000)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--res", type=int, default=40, help="a/dx of the front comparison")
    ap.add_argument("--T-end", type=float, default=2.5, help="end of the front comparison, t sqrt(2g/a)")
    ap.add_argument("--out", default="reports/bench/peers")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = {}
    # throughput at about n fluid particles
    dx = A / round(math.sqrt(args.n / 2))
    c0 = build_scene("dam_break", {"dx": dx}).c0
    dt = 0.25 * 1.3 * dx / c0
    sp = sphref_run(dx, args.steps * dt, args.threads)
    pysph(args.pysph, dx, 2 * dt, c0, args.threads)            # warm-up: compile, cache
    ps = pysph(args.pysph, dx, args.steps * dt, c0, args.threads)
    for name, r in (("sphref", sp), ("pysph", ps)):
        rows[name] = {"n_fluid": r["n_fluid"], "n_boundary": r.get("n_boundary", 0),
                      "steps": r["steps"], "wall_s": r["wall_s"],
                      "particle_steps_per_s": r["n_fluid"] * r["steps"] / r["wall_s"],
                      "particle_evaluations_per_s": 2 * r["n_fluid"] * r["steps"] / r["wall_s"]}
    ratio = rows["sphref"]["particle_evaluations_per_s"] / rows["pysph"]["particle_evaluations_per_s"]
    # the front against Koshizuka & Oka
    t_ko, z_ko = ko_data(args.pysph)
    dxf = A / args.res
    t_end = args.T_end / math.sqrt(2 * G / A)
    fs = sphref_run(dxf, t_end, args.threads)
    c0f = build_scene("dam_break", {"dx": dxf}).c0
    fp = pysph(args.pysph, dxf, t_end, c0f, args.threads)
    for name, r in (("sphref", fs), ("pysph", fp)):
        rows[name]["front_rms_error_over_a"] = front_error(r["front"], t_ko, z_ko, args.T_end)
        rows[name]["front_run_wall_s"] = r["wall_s"]
    result = {"conditions": {"dx_throughput": dx, "a_over_dx_front": args.res, "c0": c0,
                             "threads": args.threads, "steps": args.steps,
                             "T_end": args.T_end, "cpus": os.cpu_count()},
              "codes": rows, "throughput_ratio_sphref_over_pysph": ratio}
    (out / "peers.json").write_text(json.dumps(result, indent=1))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for name, r in (("sphref", fs), ("PySPH 1.0b2", fp)):
        t = np.array([p[0] for p in r["front"]]) * math.sqrt(2 * G / A)
        ax.plot(t, np.array([p[1] for p in r["front"]]) / A, label=name)
    ax.plot(t_ko, z_ko, "ko", label="Koshizuka & Oka (1996)")
    ax.set_xlabel("T = t sqrt(2 g / a)")
    ax.set_ylabel("x_front / a")
    ax.set_xlim(0, args.T_end)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "front.png", dpi=110)
    plt.close(fig)
    lines = ["# sphref beside PySPH 1.0b2: the dam break", "",
             f"Throughput at dx = a/{round(A / dx)} ({rows['sphref']['n_fluid']} fluid particles), "
             f"{args.steps} steps, {args.threads} threads, c0 = {c0:.3g} m/s, Gaussian kernel "
             f"(support 3h), h/dx = 1.3, two force evaluations per step in both (sphref: "
             f"predictor-corrector (54)-(55); PySPH: EPECIntegrator). Front error at a/{args.res} "
             f"up to T = {args.T_end}. PySPH runs WCSPH with alpha = 0.1 and 4 layers of dummy "
             f"boundary particles (counted apart); sphref the paper's scheme with mirror walls.", "",
             "| code | fluid | boundary | steps | wall [s] | particle-steps/s | particle force-evaluations/s | front RMS error / a |",
             "|---|---|---|---|---|---|---|---|"]
    for name, r in rows.items():
        lines.append(f"| {name} | {r['n_fluid']} | {r['n_boundary']} | {r['steps']} | "
                     f"{r['wall_s']:.2f} | {r['particle_steps_per_s']:.3g} | "
                     f"{r['particle_evaluations_per_s']:.3g} | {r['front_rms_error_over_a']:.3f} |")
    lines += ["", f"**Throughput ratio sphref / PySPH: {ratio:.2f}** (target: at least 2).", "",
              "![front](front.png)", ""]
    (out / "README.md").write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
