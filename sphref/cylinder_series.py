"""The cylinder's columns of a run's series: the force, its cross-check, p(theta) frames.

The force on the cylinder (``cylinder_fx/fy``) is what the fluid exchanges with the boundary,
the pair sum of eq. (51), with its hydrostatic part exact (``CylinderBoundary.report``); the
pair sum as the fluid receives it is ``cylinder_fx/fy_pairs``.  The
resultant of the sampled p(theta) is kept beside it with their ratio, and a run warns once when
the two differ in a component by more than SAMPLED_PAIRS_WARN of that component's largest
value so far (a ratio of the vectors says nothing of a horizontal wave load under a buoyancy
ten times larger, docs/cylinder.md section 7).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd

SAMPLED_PAIRS_WARN = 0.10  # warn once when a component of F_sampled - F exceeds this
#                            part of that component's largest |F| so far ...
COMPONENT_MATTERS = 0.02   # ... once that largest value is at least this part of |F|
                           # (once |F| exceeds 1e-3 rho0 pi a^2 |b|)


class CylinderSeries:
    """The series columns and p(theta) frames of a scene's cylinder, and the force warning."""

    def __init__(self, scene_name: str, solver):
        self.name, self.solver = scene_name, solver
        self.warned = False
        self.peak = {"x": 0.0, "y": 0.0}   # largest |force| so far, per component
        self.frames: list = []    # p(theta) frames not yet on disk
        self.all_frames: list = []  # every frame of this call (the result's cylinder_pressure)

    def columns(self, fluid, t: float, step: int) -> dict:
        sol = self.solver
        rep = sol.cylinder_report(fluid, t)
        force = math.hypot(rep["fx_force"], rep["fy_force"])
        ratio = math.hypot(rep["fx"], rep["fy"]) / max(force, 1e-300)   # sampled over force
        self.check_force(rep, force, t)
        frame = pd.DataFrame({"t": t, "step": step, "theta_deg": np.degrees(rep["theta"]),
                              "p": rep["p"]})
        self.frames.append(frame)
        self.all_frames.append(frame)
        return {"cylinder_fx": rep["fx_force"], "cylinder_fy": rep["fy_force"],
                "cylinder_fx_pairs": rep["fx_pairs"], "cylinder_fy_pairs": rep["fy_pairs"],
                "cylinder_fx_sampled": rep["fx"], "cylinder_fy_sampled": rep["fy"],
                "cylinder_sampled_over_pairs": ratio,
                "cylinder_gap_min_over_dx": rep["gap_min_over_dx"],
                "cylinder_reflections": sol.cylinder_reflections}

    def take_frames(self) -> list:
        """The p(theta) frames not yet on disk (handed over once)."""
        frames, self.frames = self.frames, []
        return frames

    def check_force(self, rep: dict, force: float, t: float) -> None:
        """Warn once when the sampled resultant and the force part, component by component
        (see the module notes)."""
        c, sol = self.solver.cyl, self.solver
        scale = 1e-3 * sol.rho0 * math.pi * c.a * c.a * sol.scheme.body_magnitude
        for axis in ("x", "y"):
            f_force, f_sampled = rep[f"f{axis}_force"], rep[f"f{axis}"]
            peak = self.peak[axis] = max(self.peak[axis], abs(f_force))
            if self.warned or peak <= max(COMPONENT_MATTERS * force, scale):
                continue
            apart = abs(f_sampled - f_force)
            if apart > SAMPLED_PAIRS_WARN * peak:
                self.warned = True
                warnings.warn(f"{self.name}: at t = {t:.4g} s the {axis} component of the "
                              f"resultant of the sampled surface pressure differs from the pair "
                              f"force on the cylinder by {apart / peak:.0%} of its largest value "
                              f"so far (more than {SAMPLED_PAIRS_WARN:.0%}): p(theta) is not "
                              f"consistent with the boundary's force at this resolution; "
                              f"cylinder_fx/fy report the pair force (hydrostatic part "
                              f"exact)", RuntimeWarning,
                              stacklevel=4)
