"""The run loop: time steps, the stability guard, the series, snapshots and checkpoints."""
from __future__ import annotations

import math
import signal
import threading
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
import pandas as pd

from . import io
from .eos import tait_pressure
from .integrator import Solver
from .particles import Fluid
from .cylinder_series import CylinderSeries
from .guard import Guard, InstabilityError
from .rundir import RunDirectory
from .scheme import Reinit
from .scene import AUTO
from .scenes import build_scene, declared_params
from .timestep import check_fixed_dt, stability_limits


PARALLEL_FROM = 20_000  # fluid particles from which the automatic thread count uses all cores
MIN_PARTICLES = 10      # fewer fluid particles than this is not a scene


class Interrupted(Exception):
    """Ctrl-C: the run stopped at (t, step) with a checkpoint there."""

    def __init__(self, t: float, step: int, run_dir):
        where = (f"; the checkpoint is at this state: continue with `sphref resume {run_dir}`"
                 if run_dir is not None else "")
        super().__init__(f"interrupted at t = {t:.6g} s, step {step}{where}")
        self.t, self.step = t, step


class RunComplete(Exception):
    """resume was asked for a time the run has already reached: nothing to do."""


@dataclass
class RunResult:
    fluid: Fluid
    t: float
    step: int
    series: pd.DataFrame
    wall_s: float
    dt_last: float
    clock: dict  # where to continue: runner.run(t_end, result.carry, result.clock)
    cylinder_pressure: pd.DataFrame | None = None  # (t, step, theta_deg, p) of this call's rows
    carry: Fluid | None = None  # the state ``clock`` continues from (see ``Runner.run``)

    def __post_init__(self):
        if self.carry is None:
            self.carry = self.fluid


def resolved_values(scene, solver: Solver) -> dict:
    s = scene.params
    h = scene.kernel.h
    limits = stability_limits(h, scene.c0, scene.u_max, solver.scheme.body_magnitude,
                              solver.scheme.nu, s["cfl"])
    return {"c0_m_s": scene.c0, "P0_Pa": scene.P0, "h_m": h, "support_m": scene.kernel.support,
            "n_fluid": scene.fluid.n, "dt": s["dt"] if s["dt"] != AUTO else "automatic",
            "dt_limits_s": {k: v for k, v in limits.items() if math.isfinite(v)},
            "active_terms": solver.scheme.terms(),
            **({"cylinder_centre_m": [scene.cylinder.xc, scene.cylinder.yc],
                "cylinder_radius_m": scene.cylinder.a} if scene.cylinder is not None else {})}


SNAPSHOT_BYTES_PER_PARTICLE = 80   # measured: the .npz 64 B and the .vtu 13 B per particle
SNAPSHOT_WARN_BYTES = 2e9          # warn when the snapshots would write more


class Runner:
    """Advances a scene, guards it, and writes its run directory (when it has one)."""

    def __init__(self, scene, run_dir: Path | None = None):
        self.scene = scene
        if scene.fluid.n < MIN_PARTICLES:
            raise ValueError(f"scene {scene.name} has {scene.fluid.n} fluid particles: at least "
                             f"{MIN_PARTICLES} are needed (dx too large for the domain?)")
        self.solver = Solver(scene)
        self.guard = Guard(scene, self.solver.rho0, float(scene.params["density_band"]))
        self.cylinder_series = CylinderSeries(scene.name, self.solver) \
            if scene.cylinder is not None else None
        self.params_hash = io.params_hash(declared_params(scene))  # checked on resume
        self.dir = RunDirectory(run_dir, self.params_hash) if run_dir else None
        self.run_dir = self.dir.path if self.dir is not None else None
        s = scene.params
        self.fixed_dt = 0.0 if s["dt"] == AUTO else float(s["dt"])   # 0: the automatic dt
        self.cfl = float(s["cfl"])
        self.reorder_every = int(s["reorder_every"])
        self.output_dt = float(s["output_dt"])
        self.series_dt = float(s["series_dt"])
        self.threads = int(s["threads"]) if s["threads"] != AUTO else \
            (1 if scene.fluid.n < PARALLEL_FROM else numba.config.NUMBA_NUM_THREADS)
        if self.fixed_dt > 0.0:
            sch = self.solver.scheme
            limits = stability_limits(scene.kernel.h, scene.c0, scene.u_max, sch.body_magnitude,
                                      sch.nu, self.cfl)
            check_fixed_dt(self.fixed_dt, limits, bool(s["force_dt"]))

    # -- time step ---------------------------------------------------------------------------
    def time_step(self, fluid: Fluid) -> float:
        if self.fixed_dt > 0.0:
            return self.fixed_dt
        v_max = float(np.sqrt((fluid.u ** 2 + fluid.v ** 2).max())) if fluid.n else 0.0
        sch = self.solver.scheme
        limits = stability_limits(self.scene.kernel.h, self.scene.c0, v_max, sch.body_magnitude,
                                  sch.nu, self.cfl)
        return min(limits.values())

    # -- guard -------------------------------------------------------------------------------
    def check(self, fluid: Fluid, step: int, t: float) -> None:
        """The guard's checks (sphref.guard): InstabilityError when one fails."""
        self.guard.check(fluid, step, t)

    def kept_list(self) -> dict:
        """Where the kept neighbour list was built (for the checkpoint), or nothing."""
        h = self.solver.hood
        return {} if h is None else {"hood_t": h.t_ref, "hood_x": h.x_ref, "hood_y": h.y_ref}

    # -- outputs ------------------------------------------------------------------------------
    def series_row(self, fluid: Fluid, t: float, step: int, dt: float) -> dict:
        speed2 = fluid.u ** 2 + fluid.v ** 2
        row = {"t": t, "step": step, "dt": dt,
               "kinetic_energy": float(0.5 * np.sum(fluid.m * speed2)),
               "total_mass": math.fsum(fluid.m),  # exactly rounded: independent of particle order
               "max_speed": float(np.sqrt(speed2.max())),
               "rho_min": float(fluid.rho.min()), "rho_max": float(fluid.rho.max()),
               "wall_reflections": self.solver.reflections,
               "list_rebuilds": self.solver.rebuilds}
        if self.scene.diagnostics:
            row.update(self.scene.diagnostics(fluid, t))
        if self.cylinder_series is not None:
            row.update(self.cylinder_series.columns(fluid, t, step))
        return row

    def pressure(self, fluid: Fluid) -> np.ndarray:
        s = self.solver
        return tait_pressure(fluid.rho, s.rho0, s.P0, s.gamma)

    # -- the loop ----------------------------------------------------------------------------
    def run(self, t_end: float | None = None, fluid: Fluid | None = None, clock: dict | None = None,
            progress: bool = True) -> RunResult:
        """Advance to ``t_end`` (landing on it exactly) from ``fluid`` and ``clock`` (default:
        the scene's initial state), writing the run directory's outputs on the way."""
        t_end = self.scene.t_end if t_end is None else float(t_end)
        fluid = self.scene.fluid.copy() if fluid is None else fluid
        clock = clock or {"t": 0.0, "step": 0, "next_output": 0.0, "next_series": 0.0,
                          "snapshot": 0, "reflections": 0}
        self._restore_solver(fluid, clock)
        t, step = float(clock["t"]), int(clock["step"])
        next_out, next_ser = float(clock["next_output"]), float(clock["next_series"])
        snap = int(clock["snapshot"])
        rows, kept = [], []  # rows not yet on disk, and every row of this call
        if self.cylinder_series is not None:   # the same for cylinder_pressure.csv
            self.cylinder_series.frames, self.cylinder_series.all_frames = [], []
        bar = self._progress_bar(t, t_end) if progress else None
        wall0 = time.perf_counter()
        dt = self.time_step(fluid)
        threads_before = numba.get_num_threads()
        numba.set_num_threads(min(self.threads, numba.config.NUMBA_NUM_THREADS))
        self._interrupt = False
        old_handler = self._catch_ctrl_c()
        carry = None   # (state, clock) of the last full step when the run lands on t_end
        try:
            if step == 0:
                self._check_initial(fluid)
            while True:
                if self._interrupt:
                    raise KeyboardInterrupt
                at_end = t >= t_end - 1e-12
                due = t >= next_ser - 1e-12
                if due or at_end:
                    rows.append(self.series_row(fluid, t, step, dt))
                    kept.append(rows[-1])
                    next_ser += self.series_dt if due else 0.0
                due = t >= next_out - 1e-12
                if due or at_end:
                    next_out += self.output_dt if due else 0.0
                    frames = self._take_frames()    # handed over (or dropped) at every output
                    if self.dir is not None:
                        self.dir.write_output(fluid, self.pressure(fluid), t, step, snap,
                                              self.clock(t, step, next_out, next_ser, snap + 1),
                                              rows, frames)
                    rows = []
                    snap += 1
                if at_end:
                    break
                dt = self.time_step(fluid)
                if t + dt > t_end + 1e-12:     # the last step would pass t_end: land on it
                    carry = (fluid, self.clock(t, step, next_out, next_ser, snap, end_t=t_end))
                    fluid, dt = self.land(*carry, t_end, rows, kept), t_end - t
                    t, step, rows = t_end, step + 1, []
                    break
                fluid = self.advance(fluid, t, step, dt)
                step += 1
                t += dt
                if bar is not None:
                    bar.update(round(min(t, t_end), 12) - bar.n)
                    if step % 50 == 0:
                        bar.set_postfix_str(f"step {step}, dt {dt:.3g} s", refresh=False)
        except KeyboardInterrupt:
            if self.dir is not None:     # keep what was done: a checkpoint at this state
                self.dir.write_interrupted(fluid, self.clock(t, step, next_out, next_ser, snap),
                                           rows, self._take_frames())
            raise Interrupted(t, step, self.run_dir) from None
        except OSError as err:
            if self.dir is not None:
                self.dir.note_system_error(err, t, step)
            raise
        except InstabilityError as err:
            if self.dir is not None:
                self.dir.write_failure(fluid, self.pressure(fluid), self.clock(t, step, t, t, -1),
                                       err, rows, self._take_frames())
            # nothing is lost: the rows up to the last good state travel with the error
            err.series, err.cylinder_pressure = self.collected(kept)
            raise
        finally:
            if old_handler is not None:
                signal.signal(signal.SIGINT, old_handler)
            numba.set_num_threads(threads_before)
            if bar is not None:
                bar.update(round(min(t, t_end), 12) - bar.n)
                bar.close()
            self.release_lock()
        wall = time.perf_counter() - wall0
        if self.dir is not None:
            self.dir.write_status(state="finished", t=t, step=step, wall_s=wall)
        series, pressure = self.collected(kept)
        if carry is None:
            carry = (fluid, self.clock(t, step, next_out, next_ser, snap))
        return RunResult(fluid, t, step, series, wall, dt, carry[1], pressure, carry[0])

    def _restore_solver(self, fluid: Fluid, clock: dict) -> None:
        """The solver's counters and kept neighbour list as the clock says (a resume)."""
        self.solver.reflections = int(clock.get("reflections", 0))
        if "hood_t" in clock and self.solver.hood is None:   # resumed: the kept list as it was
            self.solver.restore_neighbourhood(fluid, clock["hood_x"], clock["hood_y"],
                                              clock["hood_t"], float(clock["t"]))
        self.solver.rebuilds = int(clock.get("rebuilds", 0))
        self.solver.cylinder_reflections = int(clock.get("cylinder_reflections", 0))

    def _progress_bar(self, t: float, t_end: float):
        from tqdm import tqdm
        return tqdm(total=round(t_end, 12), initial=round(t, 12), unit="s(sim)",
                    desc=self.scene.name,
                    bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.4g}/{total:.4g} s "
                               "[{elapsed}<{remaining}, {rate_fmt}{postfix}]")

    def _check_initial(self, fluid: Fluid) -> None:
        """A state that fails the guard before any step is a settings error, not an
        instability: no last_good state is written."""
        try:
            self.check(fluid, 0, 0.0)
        except InstabilityError as err:
            if self.dir is not None:
                self.dir.write_status(state="invalid", message=str(err))
            raise ValueError(f"the initial state of {self.scene.name} is invalid before any "
                             f"step ({str(err).split(': ', 1)[-1]}): check the settings; no "
                             f"last_good state was written") from None

    def _take_frames(self) -> list:
        """The cylinder's p(theta) frames not yet on disk (handed over once)."""
        return self.cylinder_series.take_frames() if self.cylinder_series is not None else []

    def advance(self, fluid: Fluid, t: float, step: int, dt: float) -> Fluid:
        """One step of eqs. (54)-(55) from (t, step), checked, with eq. (53) and the reorder
        where they fall due."""
        new = self.solver.step(fluid, t, dt)
        self.check(new, step + 1, t + dt)
        reinit = self.solver.scheme.density
        if isinstance(reinit, Reinit) and (step + 1) % reinit.every == 0:
            self.solver.reinitialise(new, t + dt)
        if self.reorder_every and (step + 1) % self.reorder_every == 0:
            self.solver.sort_for_locality(new)
        return new

    def land(self, fluid: Fluid, clock: dict, t_end: float, rows: list, kept: list) -> Fluid:
        """The shortened last step onto t_end exactly, and the run's end outputs there.

        Series, snapshot and status say t_end. The run's own trajectory stays the sequence of
        full steps: the checkpoint holds the state of the last full step (its clock carries
        ``end_t``), and the solver's kept list and counters are put back as they were before
        the shortened step, so that extending the run (``resume --t-end``, or
        ``runner.run(t2, result.carry, result.clock)``) gives the bits of a run straight to the
        later time; the rows of the shortened step (its step number is past the checkpoint's)
        are dropped on resume, as every row after a checkpoint is.
        """
        t, step, snap = float(clock["t"]), int(clock["step"]), int(clock["snapshot"])
        kept_state = self.solver.mutable_state()
        landed = self.advance(fluid, t, step, t_end - t)
        rows.append(self.series_row(landed, t_end, step + 1, t_end - t))
        kept.append(rows[-1])
        self.solver.restore_state(kept_state)
        if self.dir is not None:
            self.dir.write_landing(landed, self.pressure(landed), t_end, step + 1, snap, fluid,
                                   clock, rows, self._take_frames())
        return landed

    def clock(self, t: float, step: int, next_out: float, next_ser: float, snapshot: int,
              **extra) -> dict:
        """Where a run continues from (t, step): the next output and series times, the next
        snapshot's number, the solver's counters and its kept neighbour list."""
        return {"t": t, "step": step, "next_output": next_out, "next_series": next_ser,
                "snapshot": snapshot, "reflections": self.solver.reflections,
                "rebuilds": self.solver.rebuilds,
                "cylinder_reflections": self.solver.cylinder_reflections,
                **self.kept_list(), **extra}

    # -- run directory -----------------------------------------------------------------------
    def start(self, force: bool = False) -> None:
        """Create the run directory (``RunDirectory.create``: what --force may replace); warn
        when the snapshot schedule would fill more than a few GB of it."""
        self.dir.create(self.scene, declared_params(self.scene),
                        resolved_values(self.scene, self.solver), force)
        count = int(self.scene.t_end / self.output_dt) + 2        # the outputs and the end
        size = count * self.scene.fluid.n * SNAPSHOT_BYTES_PER_PARTICLE
        if size > SNAPSHOT_WARN_BYTES:
            warnings.warn(f"{self.scene.name}: the snapshots (output_dt={self.output_dt:g} s to "
                          f"t_end={self.scene.t_end:g} s: {count} of {self.scene.fluid.n} "
                          f"particles) will write about {size / 1e9:.1f} GB to {self.run_dir}; "
                          f"a larger output_dt writes less", RuntimeWarning, stacklevel=2)

    def _catch_ctrl_c(self):
        """Ctrl-C sets a flag that the loop reads between steps (a signal inside a numba call
        would not stop it cleanly); returns the previous handler (None off the main thread)."""
        if threading.current_thread() is not threading.main_thread():
            return None

        def handler(signum, frame):
            self._interrupt = True
        return signal.signal(signal.SIGINT, handler)

    def hold_lock(self) -> None:
        if self.dir is not None:
            self.dir.hold_lock()

    def release_lock(self) -> None:
        if self.dir is not None:
            self.dir.release_lock()

    def collected(self, kept: list):
        """This call's series (from disk when there is a run directory) and cylinder pressure."""
        series = self.dir.read_series() if self.dir is not None else pd.DataFrame(kept)
        frames = self.cylinder_series.all_frames if self.cylinder_series is not None else []
        pressure = pd.concat(frames, ignore_index=True) if frames else None
        return series, pressure


def resume(run_dir: Path, t_end: float | None = None, progress: bool = True) -> RunResult:
    """Continue a run from its checkpoint (same bits as an uninterrupted run)."""
    run_dir = Path(run_dir)
    doc = io.read_scene(run_dir)
    scene = build_scene(doc["scene"]["name"], doc["parameters"])
    fluid, clock = io.read_checkpoint(run_dir / io.CHECKPOINT_FILE)
    if fluid.n != scene.fluid.n:
        raise ValueError(f"checkpoint of {run_dir} holds {fluid.n} particles but its scene.toml "
                         f"builds {scene.fluid.n}: they do not belong together; nothing was changed")
    saved = clock.pop("params_hash", None)
    if saved is not None:
        if str(saved) != io.params_hash(declared_params(scene)):
            raise ValueError(f"checkpoint of {run_dir} was written with other parameters than its "
                             f"scene.toml now holds; nothing was changed")
    t_end = scene.t_end if t_end is None else float(t_end)
    if not math.isfinite(t_end):
        raise ValueError(f"resume --t-end {t_end!r} must be a finite time [s]")
    if t_end < min(float(clock["t"]), scene.t_end) - 1e-12:
        raise ValueError(f"resume --t-end {t_end:g} s is before the checkpoint of {run_dir} "
                         f"(t = {clock['t']:.6g} s); nothing was changed")
    reached = float(clock.get("end_t", clock["t"]))   # end_t: the run landed there
    if t_end <= reached + 1e-12:
        raise RunComplete(f"the run in {run_dir} is complete at t = {reached:.6g} s; "
                          f"nothing was changed (give a later --t-end to continue it)")
    runner = Runner(scene, run_dir)
    runner.hold_lock()
    runner.dir.drop_after(int(clock["step"]))   # the resumed run writes those rows again
    return runner.run(t_end, fluid, clock, progress)
