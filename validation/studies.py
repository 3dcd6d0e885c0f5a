"""Validation of the flume (issue: the paper's experiment): each study runs the scene
``cylinder_flume``, compares with theory or with the paper's statements, and gives a verdict.

Studies (``python -m validation --study NAME``):

* ``wave``       -- the generated wave without the cylinder against linear long-wave theory for
  a piston, eta = d U / sqrt(g d) travelling at sqrt(g d), and the simple-wave (Riemann)
  correction eta/d = (1 + U / (2 c))^2 - 1, for several A_m, before the reflection returns.
* ``viscous``    -- Section 6's claim that the viscous and inviscid solutions differ by second
  order small quantities: the difference of cylinder force and gauge records between an
  inviscid run and one with water's viscosity (Morris et al. 1997 form), against resolution.
* ``preset``     -- the paper's P0 = 1e3 Pa and dt = 2e-4 s against the default sound speed.
* ``resolution`` -- cylinder force and pressure at several D/dx, with the observed convergence.
* ``figures``    -- the paper's figures (no numbers in the paper) against what our run shows.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from sphref.run import InstabilityError, Runner
from sphref.scenes import build_scene

G = 9.81


def run_flume(overrides: dict, progress: bool = False):
    """One flume run in memory: (scene, series, cylinder pressure table, wall seconds, error,
    result).  A run that goes unstable returns its series up to the last good state, and the
    error's message."""
    scene = build_scene("cylinder_flume", overrides)
    runner = Runner(scene)
    t0 = time.perf_counter()
    try:
        res = runner.run(progress=progress)
        return scene, res.series, res.cylinder_pressure, time.perf_counter() - t0, None, res
    except InstabilityError as err:
        ser = err.series if err.series is not None and len(err.series) else None
        return scene, ser, err.cylinder_pressure, time.perf_counter() - t0, str(err), None


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, axes, path: Path, legend: int = 8) -> None:
    """Legend and grid on every panel, then write the figure and close it."""
    for ax in axes:
        ax.legend(fontsize=legend)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)


# -- the generated wave ------------------------------------------------------------------------

def long_wave_elevation(t, x, piston, d, g=G):
    """Linear long-wave theory: eta(x, t) = d v_g(t - x / c) / c, c = sqrt(g d)."""
    c = math.sqrt(g * d)
    return d / c * piston.velocity(np.asarray(t) - x / c)


def simple_wave_elevation(t, x, piston, d, g=G):
    """The simple wave of the shallow-water equations: u = 2 (sqrt(g (d + eta)) - sqrt(g d)),

    so eta = d [(1 + U/(2c))^2 - 1] for a plate speed U (the Riemann invariant carried from
    the plate); taken along the linear characteristic x = c t (its first correction).
    """
    c = math.sqrt(g * d)
    U = piston.velocity(np.asarray(t) - x / c)
    return d * ((1.0 + U / (2.0 * c)) ** 2 - 1.0)


def study_wave(quick: bool, out: Path) -> dict:
    d, length = 0.3, 3.0
    dx = 0.015 if quick else 0.0125
    amps = (0.05, 0.2) if quick else (0.05, 0.1, 0.2, 0.4)
    gauges = (0.75, 1.5)
    c = math.sqrt(G * d)
    # the plateau (t_d = 1 s) has passed the farther gauge, and the front reflected at the far
    # wall, back at gauge x at (2 L - x) / c, has not yet returned
    t_end = min(max(gauges) / c + 1.1, min((2 * length - gx) / c for gx in gauges) - 0.1)
    rows, records = [], {}
    for A in amps:
        scene, ser, _, wall, err, _ = run_flume({"cylinder": "none", "A_m": A, "dx": dx,
                                                 "t_end": t_end, "gauges": gauges,
                                                 "series_dt": 0.01, "output_dt": 10.0})
        piston = scene.forcing
        for gx in gauges:
            row = {"A_m": A, "epsilon": A / c, "gauge_x": gx, "wall_s": wall,
                   "failure": err or ""}
            if ser is not None:
                eta = ser[f"eta_{gx:g}"].to_numpy()
                t = ser["t"].to_numpy()
                lin = long_wave_elevation(t, gx, piston, d)
                sw = simple_wave_elevation(t, gx, piston, d)
                plateau = d * A / c
                # the plateau: while the linear prediction is within 2 % of d A / c
                on = lin > 0.98 * plateau
                row.update(theory_plateau_m=plateau,
                           measured_plateau_m=float(np.mean(eta[on])) if on.any() else math.nan,
                           simple_wave_plateau_m=float(np.mean(sw[on])) if on.any() else math.nan,
                           rms_vs_linear=float(np.sqrt(np.mean((eta - lin) ** 2)) / plateau),
                           arrival_delay_s=float(t[np.argmax(eta > 0.5 * plateau)]
                                                 - t[np.argmax(lin > 0.5 * plateau)]))
                row["plateau_ratio"] = row["measured_plateau_m"] / plateau
                records[(A, gx)] = (t, eta, lin, sw)
            rows.append(row)
    df = pd.DataFrame(rows)
    # verdict: linear theory holds where its first correction (eps/4) is small
    small = df[df["epsilon"] <= 0.06]
    ok = bool((np.abs(small["plateau_ratio"] - 1.0) <= 0.10).all())
    plt = _plt()
    fig, axes = plt.subplots(len(amps), 1, figsize=(8, 2.4 * len(amps)), sharex=True,
                             squeeze=False)
    for ax, A in zip(axes[:, 0], amps):
        for gx in gauges:
            if (A, gx) not in records:
                continue
            t, eta, lin, sw = records[(A, gx)]
            line, = ax.plot(t, 100 * eta, label=f"SPH, x = {gx:g} m")
            ax.plot(t, 100 * lin, "--", color=line.get_color(), lw=0.8, label="linear long wave")
            ax.plot(t, 100 * sw, ":", color=line.get_color(), lw=0.8, label="simple wave")
        ax.set_title(f"A_m = {A:g} m/s (A_m / sqrt(g d) = {A / c:.3f})", fontsize=9)
        ax.set_ylabel("eta [cm]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out / "wave.png", dpi=110)
    plt.close(fig)
    return {"table": df, "verdict": "PASS" if ok else "FAIL",
            "requirement": "the generated wave's plateau within 10 % of linear long-wave theory "
                           "(d A_m / sqrt(g d)) where A_m / sqrt(g d) <= 0.06 (the simple-wave "
                           "correction eps/4 is then below 1.5 %), before the reflection returns",
            "conditions": f"flume without cylinder, d = {d} m, L = {length} m, dx = {dx} m "
                          f"(d/dx = {d / dx:g}), half pulse, eta = 10 1/s, n = 3, t_d = 1 s, "
                          f"run to t = {t_end:.2f} s; gauges read the water column's volume "
                          f"(gauge_method = volume, docs/choices.md)",
            "figures": ["wave.png"]}


# -- viscous against inviscid ------------------------------------------------------------------

def _common(a: pd.DataFrame, b: pd.DataFrame) -> pd.DataFrame:
    """The rows of a within the time both runs reached (one of them may have stopped early)."""
    return a[a["t"] <= min(a["t"].max(), b["t"].max()) + 1e-12]


def _difference(a: pd.DataFrame, b: pd.DataFrame, col: str) -> float:
    a = _common(a, b)
    t = a["t"].to_numpy()
    vb = np.interp(t, b["t"].to_numpy(), b[col].to_numpy())
    return float(np.sqrt(np.mean((a[col].to_numpy() - vb) ** 2)))


def study_viscous(quick: bool, out: Path) -> dict:
    ladder = (0.0125,) if quick else (0.0125, 0.01)
    t_end = 1.8
    rows, kept = [], {}
    for dx in ladder:
        base = {"dx": dx, "t_end": t_end, "series_dt": 0.01, "output_dt": 10.0}
        inv = run_flume(base)
        vis = run_flume({**base, "viscosity": "morris1997", "mu": 1.0e-3})
        row = {"dx": dx, "D_over_dx": 0.1 / dx, "wall_s": inv[3] + vis[3],
               "failure": " / ".join(e for e in (inv[4], vis[4]) if e)}
        if inv[1] is not None and vis[1] is not None:
            a, b = inv[1], vis[1]
            ac = _common(a, b)            # compared over the time both runs reached
            F = float(np.sqrt(np.mean(ac["cylinder_fx"] ** 2)))
            row.update(t_compared_s=float(ac["t"].max()), force_rms_inviscid=F,
                       force_diff_rms=_difference(a, b, "cylinder_fx"),
                       gauge_diff_rms=max(_difference(a, b, c) for c in a if c.startswith("eta_")),
                       gauge_rms=max(float(np.sqrt(np.mean(ac[c] ** 2))) for c in a
                                     if c.startswith("eta_")))
            row["force_rel_diff"] = row["force_diff_rms"] / F
            row["gauge_rel_diff"] = row["gauge_diff_rms"] / row["gauge_rms"]
            kept[dx] = (a, b)
        rows.append(row)
    df = pd.DataFrame(rows)
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    for dx, (a, b) in kept.items():
        l, = axes[0].plot(a["t"], a["cylinder_fx"], label=f"inviscid, dx = {dx:g}")
        axes[0].plot(b["t"], b["cylinder_fx"], "--", color=l.get_color(), label=f"mu = 1e-3, dx = {dx:g}")
        g = [c for c in a if c.startswith("eta_")][1]
        l, = axes[1].plot(a["t"], 100 * a[g], label=f"inviscid, dx = {dx:g}")
        axes[1].plot(b["t"], 100 * b[g], "--", color=l.get_color(), label=f"mu = 1e-3, dx = {dx:g}")
    axes[0].set_ylabel("F_x [N/m]")
    axes[1].set_ylabel("eta at the cylinder's gauge [cm]")
    for ax in axes:
        ax.set_xlabel("t [s]")
    _save(fig, axes, out / "viscous.png", legend=7)
    ok = bool(len(df) and (df["failure"] == "").all()
              and (df.get("force_rel_diff", pd.Series([np.inf])) <= 0.05).all()
              and (df.get("gauge_rel_diff", pd.Series([np.inf])) <= 0.05).all())
    return {"table": df, "verdict": "PASS" if ok else "FAIL",
            "requirement": "Section 6: the viscous (water, mu = 1e-3 Pa s) and inviscid solutions "
                           "differ by second-order small quantities; taken as: the RMS difference "
                           "of the cylinder force and of every gauge record at most 5 % of the "
                           "inviscid RMS",
            "conditions": f"flume with the eq31 cylinder, half pulse, t_end = {t_end} s; "
                          f"viscous form morris1997 with eq31 tangential velocities (no-slip)",
            "figures": ["viscous.png"]}


# -- the paper's preset ------------------------------------------------------------------------

def study_preset(quick: bool, out: Path) -> dict:
    dx, t_end = 0.0125, 1.8
    rows, kept = [], {}
    for preset in ("default", "paper"):
        ov = {"dx": dx, "t_end": t_end, "preset": preset, "series_dt": 0.01, "output_dt": 10.0,
              "density_band": 0.5}
        scene, ser, _, wall, err, res = run_flume(ov)
        row = {"preset": preset, "c0_m_s": scene.c0, "P0_Pa": scene.P0,
               "dt_s": "automatic" if scene.params["dt"] == "auto" else scene.params["dt"], "wall_s": wall, "failure": err or "",
               "rho_max_over_rho0_t0": float(scene.fluid.rho.max() / scene.params["rho0"])}
        if ser is not None:
            row.update(t_reached_s=float(ser["t"].max()),
                       rho_max_over_rho0=float(ser["rho_max"].max() / 1000.0),
                       rho_min_over_rho0=float(ser["rho_min"].min() / 1000.0),
                       force_x_max=float(ser["cylinder_fx"].abs().max()),
                       force_y_mean=float(ser["cylinder_fy"].mean()),
                       buoyancy_rho0_g_V=1000.0 * G * math.pi * 0.05 ** 2,
                       max_speed=float(ser["max_speed"].max()))
            kept[preset] = ser
        rows.append(row)
    df = pd.DataFrame(rows)
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.6))
    for preset, ser in kept.items():
        axes[0].plot(ser["t"], ser["cylinder_fx"], label=preset)
        axes[1].plot(ser["t"], ser["cylinder_fy"], label=preset)
        axes[2].plot(ser["t"], ser["rho_max"] / 1000.0, label=preset)
    for ax, lab in zip(axes, ("F_x [N/m]", "F_y [N/m]", "rho_max / rho0")):
        ax.set_ylabel(lab)
        ax.set_xlabel("t [s]")
    _save(fig, axes, out / "preset.png")
    return {"table": df, "verdict": preset_verdict(df),
            "requirement": "each preset shall keep the dynamic density change within 1 % (the "
                           "weakly-compressible assumption behind the paper's incompressible "
                           "fluid): max rho over the run at most 1 % above max rho at t = 0 (the "
                           "hydrostatic compression at the bottom, gH/c0^2, is the sound-speed "
                           "rule's own 1 % and is not counted), and run to the end",
            "conditions": f"flume with the eq31 cylinder, dx = {dx} m, t_end = {t_end} s, "
                          f"density band widened to 0.5 so that the paper's preset can run",
            "figures": ["preset.png"]}


def preset_verdict(df: pd.DataFrame) -> str:
    """PASS per preset where it ran to the end and max rho rose at most 1 % above its t = 0 value."""
    out = []
    for _, r in df.iterrows():
        rise = r.get("rho_max_over_rho0", np.nan) / r["rho_max_over_rho0_t0"] - 1.0
        ok = (not isinstance(r["failure"], str) or not r["failure"]) and rise <= 0.01
        out.append(f"{r['preset']}: {'PASS' if ok else 'FAIL'} (max rho +{100 * rise:.1f} %)")
    return " / ".join(out)


# -- resolution ----------------------------------------------------------------------------------

def study_resolution(quick: bool, out: Path, ladder=None) -> dict:
    # the gap D/2 must hold one support radius (3.9 dx): D/dx >= 8; three rungs even in the
    # quick ladder so that an order can be observed (cost ~ (D/dx)^3: 4, 10, 21 min on 2 cores)
    ladder = ladder or ((8, 11, 14) if quick else (10, 20, 40))
    t_end = 1.5
    rows, kept = [], {}
    for n in ladder:
        scene, ser, pres, wall, err, _ = run_flume({"d_over_dx": n, "t_end": t_end,
                                                    "series_dt": 0.01, "output_dt": 10.0})
        row = {"D_over_dx": n, "dx": scene.dx, "n_fluid": scene.fluid.n, "wall_s": wall,
               "failure": err or ""}
        if ser is not None:
            row.update(t_reached_s=float(ser["t"].max()),
                       force_x_max=float(ser["cylinder_fx"].max()),
                       force_x_min=float(ser["cylinder_fx"].min()),
                       force_x_rms=float(np.sqrt(np.mean(ser["cylinder_fx"] ** 2))),
                       gap_min_over_dx=float(ser["cylinder_gap_min_over_dx"].min()))
            kept[n] = (ser, pres)
        rows.append(row)
    df = pd.DataFrame(rows)
    # observed order of the force amplitude from the three finest rungs (Richardson)
    order = math.nan
    # a rung that stopped early has a force over a shorter time: it takes no part in the order
    ok_rows = (df[df["failure"] == ""].dropna(subset=["force_x_max"]) if "force_x_max" in df
               else df.iloc[0:0])
    if len(ok_rows) >= 3:
        f = ok_rows["force_x_max"].to_numpy()[-3:]
        r = ok_rows["D_over_dx"].to_numpy()[-3:].astype(float)
        if (f[1] - f[0]) * (f[2] - f[1]) > 0 and abs(f[2] - f[1]) > 0:
            # equal ratios are not assumed: solve |f1-f0| / |f2-f1| = (h0^p - h1^p)/(h1^p - h2^p)
            from scipy.optimize import brentq
            h = 1.0 / r
            def g(p):
                return (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - (f[1] - f[0]) / (f[2] - f[1])
            try:
                order = brentq(g, 0.05, 6.0)
            except ValueError:
                order = math.nan
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    for n, (ser, pres) in kept.items():
        axes[0].plot(ser["t"], ser["cylinder_fx"], label=f"D/dx = {n}")
        if pres is not None:
            t_pick = pres["t"].unique()[np.argmax(np.abs(ser["cylinder_fx"].to_numpy()))]
            one = pres[np.isclose(pres["t"], t_pick)]
            axes[1].plot(one["theta_deg"], one["p"], label=f"D/dx = {n}, t = {t_pick:.2f} s")
    axes[0].set_xlabel("t [s]")
    axes[0].set_ylabel("F_x [N/m]")
    axes[1].set_xlabel("theta [deg]")
    axes[1].set_ylabel("p [Pa] at the time of the largest |F_x|")
    _save(fig, axes, out / "resolution.png")
    return {"table": df, "verdict": ("order %.2f" % order) if order == order else
            "no observed order (fewer than three converging rungs)",
            "requirement": "the cylinder force shall converge with resolution; the observed "
                           "order from the three finest rungs is reported",
            "conditions": f"flume with the eq31 cylinder, half pulse, t_end = {t_end} s, "
                          f"ladder D/dx = {list(ladder)}",
            "figures": ["resolution.png"]}


PAPER_FIGURES = [
    ("Fig. 5", "velocity and displacement of the generator plate for the half pulse (5a) and "
     "the finite pulse (5b); no numbers given",
     "generator.png: eq. (48) superposed (half: V(t) - V(t - t_d); finite: V(t) - 2V(t - t_d) + "
     "V(t - 2t_d)); the half pulse ends displaced by A_m t_d, the finite pulse at rest where it "
     "started - as the text says of 5a and 5b"),
    ("Figs. 6-7", "particle positions and dimensionless velocities (eq. 56); 'the SPH "
     "formulation seems sufficiently accurate to describe main features ... even for big "
     "displacements'",
     "snapshots.png (make run, D/dx = 8): matches - a long wave leaves the plate and passes over "
     "the cylinder at 1.2-1.6 s, the speed largest below the crest and around the cylinder; does "
     "not match - from t = 1.1 s the fluid around the cylinder is disordered and particles cross "
     "its surface (1 130 reflections by 1.8 s), and before the wave arrives the fluid next to "
     "it already moves at a few cm/s, which the paper's smooth fields do not show"),
    ("Figs. 8-9", "the pressure distribution over the cylinder for 5a and 5b; 'a lower accuracy "
     "... within areas close to the fluid boundaries'",
     "cylinder_pressure.png: matches - the hydrostatic distribution (largest at the bottom, "
     "theta = 270 deg) carries the wave's dynamic part, the paper's 'lower accuracy close to the "
     "boundaries' too; does not match - the sampled surface pressure is noisy enough that its "
     "resultant (up to 450 N/m) is ten times the pair-force cross-check (40-50 N/m) and forty "
     "times a long-wave inertia estimate (about 10 N/m); the potential_flow_cylinder case "
     "measures the error against an analytic answer (reports/baseline, make verify)"),
]


def study_figures(quick: bool, out: Path) -> dict:
    df = pd.DataFrame(PAPER_FIGURES, columns=["paper figure", "what the paper says",
                                              "what sphref's make run shows"])
    return {"table": df, "verdict": "qualitative (the paper gives no numbers): the wave matches, "
                                    "the flow and pressure at the cylinder do not",
            "requirement": "the run's figures shall show what the paper's text says of Figs. 5-9",
            "conditions": "figures of `make run` (half pulse) and `make run-finite`; see README",
            "figures": []}


STUDIES = {"wave": study_wave, "viscous": study_viscous, "preset": study_preset,
           "resolution": study_resolution, "figures": study_figures}
