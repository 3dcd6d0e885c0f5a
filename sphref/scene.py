"""Scenes as data: parameters with units and ranges, the solver settings, and the registry.

A scene is built by a plain Python function (``sphref.scenes``) from keyword parameters; a
TOML file or ``--set name=value`` only sets those parameters.  Every parameter is declared as
a :class:`Param` (default, unit, allowed range or choices, meaning), so bad input gets an error
that names the setting and what is allowed, and ``sphref scenes`` can list them all.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .cylinder.boundaries import METHODS as CYLINDER_METHODS
from .cylinder import CARRY_DEPTH, PRESSURES as CYLINDER_PRESSURES, \
    SAMPLINGS as CYLINDER_SAMPLINGS
from .kernels import KERNEL_EVALS, KERNEL_IDS, Kernel
from .momentum import PRESSURE_GRADIENTS
from .neighbours import OPEN, Box
from .particles import Fluid
from .diffusion import FORMS as DIFFUSION_FORMS
from .viscosity import FORMS as VISCOUS_FORMS
from .walls import MIRROR_PRESSURES, WALL_CROSSINGS, WALL_REPULSIONS


@dataclass(frozen=True)
class Param:
    name: str
    default: Any
    unit: str
    doc: str
    lo: float | None = None
    hi: float | None = None
    choices: tuple | None = None
    auto: type | None = None   # the setting may be "auto" (its default), else a number of this type

    def allowed(self) -> str:
        if self.auto is not None:
            lo = "-inf" if self.lo is None else f"{self.lo:g}"
            hi = "inf" if self.hi is None else f"{self.hi:g}"
            return f"auto, or {lo} < {self.name} <= {hi}"
        if self.choices:
            return "one of " + ", ".join(map(str, self.choices))
        if isinstance(self.default, bool):
            return "true or false"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{lo} <= {self.name} <= {hi}"

    def coerce(self, value):
        """Convert ``value`` (a string from the CLI, or a TOML value) and check it.

        A setting with ``auto`` takes ``"auto"``; 0, its spelling before version 2 (run
        directories and study tables written then), reads as ``"auto"`` too.
        """
        if self.auto is not None:
            if isinstance(value, str) and value.strip().lower() == AUTO:
                return AUTO
            try:
                if not isinstance(value, bool) and float(value) == 0.0:
                    return AUTO
            except (TypeError, ValueError):
                pass                 # not a number: the conversion below names the error
        d = self.auto(0) if self.auto is not None else self.default
        if isinstance(value, bool) and not isinstance(d, bool):
            raise ValueError(f"setting {self.name}={value!r} is a boolean; allowed: "
                             f"{self.allowed()} [{self.unit}]")
        try:
            if isinstance(d, bool):
                if isinstance(value, str):
                    low = value.strip().lower()
                    if low not in ("true", "false", "1", "0", "yes", "no"):
                        raise ValueError
                    value = low in ("true", "1", "yes")
                elif isinstance(value, bool) or (isinstance(value, int) and value in (0, 1)):
                    value = bool(value)
                else:               # a float or any other number is no boolean (1.5 is not true)
                    raise ValueError
            elif isinstance(d, int) and not isinstance(d, bool):
                fv = float(value)
                if not math.isfinite(fv) or fv != int(fv):
                    raise ValueError
                value = int(fv)
            elif isinstance(d, float):
                value = float(value)
            elif isinstance(d, (list, tuple)):
                if isinstance(value, str):
                    value = [float(v) for v in value.split(",") if v.strip()]
                value = tuple(float(w) for v in value        # [[x, y], ...] reads as x, y, ...
                              for w in (v if isinstance(v, (list, tuple)) else (v,)))
                if not all(math.isfinite(v) and (self.lo is None or v >= self.lo) and
                           (self.hi is None or v <= self.hi) for v in value):
                    raise ValueError
            else:
                value = str(value)
        except (TypeError, ValueError):
            what = f"{type(d).__name__} or auto" if self.auto is not None else type(d).__name__
            raise ValueError(f"setting {self.name}={value!r} is not a valid "
                             f"{what}; allowed: {self.allowed()} [{self.unit}]") from None
        if self.choices and value not in self.choices:
            raise ValueError(f"setting {self.name}={value!r} is not allowed; allowed: {self.allowed()}")
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not math.isfinite(value) or (self.lo is not None and value < self.lo) or \
                    (self.hi is not None and value > self.hi):
                raise ValueError(f"setting {self.name}={value!r} is out of range; allowed: "
                                 f"{self.allowed()} [{self.unit}]")
        return value


AUTO = "auto"   # a setting derived from the others (Param.auto); never 0 for "automatic"

# The option menus, each declared once (a scene that narrows one takes a subset of it).
VISCOSITIES = tuple(VISCOUS_FORMS)                         # sphref.viscosity
DENSITY_FILTERS = ("auto", "reinit", "none", *DIFFUSION_FORMS)   # eq. (53) or sphref.diffusion
SHIFTINGS = ("auto", "none", "lind2012")                  # sphref.shifting
STABILISATIONS = ("auto", "ordered", "paper")             # what the auto terms resolve to
STABILISATION_DOC = ("what viscosity, density_filter and shifting resolve to where they are "
                     "auto: ordered (Monaghan's artificial viscosity with alpha = 0.01, "
                     "antuono2010 density diffusion, lind2012 shifting: the terms that keep "
                     "the particles in order, docs/choices.md) or paper (inviscid, eq. 53 "
                     "every reinit_every steps, no shifting); auto = ordered with a cylinder, "
                     "paper without")
SHIFTING_REGIONS = ("fluid", "cylinder")
CYLINDER_FILLS = ("rings", "packed", "lattice")           # sphref.cylinder.fill
CYLINDER_FILL_MASSES = ("area", "lattice")                # sphref.cylinder.fill.ring_volume
CYLINDER_SLIPS = ("auto", "no", "free")                   # scene.cylinder_no_slip

# Settings every scene accepts (its own defaults may differ: Scene functions pass them on).
SOLVER_PARAMS = (
    Param("h_over_dx", 1.3, "-", "smoothing length over particle spacing", 1.0, 3.0),
    Param("R", 3.0, "-", "kernel support over h (Gaussians; eq. 13)", 1.5, 5.0),
    Param("kernel", "gaussian_normalised", "-", "smoothing kernel", choices=tuple(KERNEL_IDS)),
    Param("kernel_eval", "exact", "-",
          "the Gaussians' exponential: exact (within 1 ulp, kernels.exp_minus) or table (linear "
          "interpolation in q^2 at steps of 9/4096, relative error at most 6.0e-7 at any R; "
          "sphref.kernels)",
          choices=KERNEL_EVALS),
    Param("rho0", 1000.0, "kg/m^3", "reference density", 1.0, 1e5),
    Param("gamma", 7.0, "-", "Tait exponent of eq. (6)", 1.0, 10.0),
    Param("gravity", 9.81, "m/s^2", "gravitational acceleration g, b = (0, -g)", 0.0, 100.0),
    Param("stabilisation", "auto", "-", STABILISATION_DOC, choices=STABILISATIONS),
    Param("viscosity", "auto", "-",
          "viscous force: none, szmidt2014 (the paper, eqs. 46-47), szmidt2014_rescaled (x 4/5), "
          "morris1997, monaghan1992; auto = monaghan1992 as an artificial viscosity (alpha "
          "0.01, free slip at the cylinder) under stabilisation = ordered, none under paper "
          "(docs/cylinder.md section 10)", choices=("auto", *VISCOSITIES)),
    Param("mu", 1.0e-3, "Pa s", "dynamic viscosity (water: 1.0e-3) when viscosity is not none",
          0.0, 1e6),
    Param("alpha", AUTO, "-", "Monaghan (1992) alpha; auto: 0.01 where viscosity = auto chose "
          "monaghan1992, else it matches mu: alpha = 8 nu / (h c0)", 0.0, 1e6, auto=float),
    Param("beta", 0.0, "-", "Monaghan (1992) beta", 0.0, 1e6),
    Param("sound_speed", "rule", "-",
          "rule: c0 = 10 max(sqrt(g H), U_max) (default); paper: P0 = 1e3 Pa, c0 = 2.65 m/s",
          choices=("rule", "paper")),
    Param("c0", AUTO, "m/s", "explicit sound speed; auto takes it from sound_speed", 0.0, 1e4,
          auto=float),
    Param("c0_factor", 1.0, "-", "factor on the sound speed however it is set (sound_speed or "
          "c0), P0 following it (eq. 7): a study's Mach-number axis; 1 leaves it", 0.05, 100.0),
    Param("dt", AUTO, "s", "fixed time step (the paper: 2e-4); auto: the stability limits",
          0.0, 1.0, auto=float),
    Param("force_dt", False, "-", "accept a fixed dt that breaks a stability limit"),
    Param("cfl", 0.25, "-", "acoustic Courant number of the automatic dt", 0.01, 1.0),
    Param("pressure_gradient", "eq51", "-",
          "pressure acceleration: eq51 (the paper), difference (Monaghan 1992) or corrected "
          "(the difference form times L^-1, Bonet & Lok 1999: exact for a linear pressure on "
          "any arrangement; momentum not conserved pair by pair, unstable at a free surface, "
          "the cylinder's pair force stays eq. 51's reaction; sphref.momentum, docs/choices.md)",
          choices=PRESSURE_GRADIENTS),
    Param("xsph_eps", 0.5, "-", "XSPH coefficient of eq. (52); 0.5 is the paper's form, 0 is off",
          0.0, 1.0),
    Param("reinit_every", 30, "steps", "density_filter = reinit: eq. (53) every N steps; 0 = never",
          0, 100000),
    Param("reinit_kernel", "shepard", "-", "eq. (53) with the plain kernel or the Shepard kernel (17)",
          choices=("plain", "shepard")),
    Param("density_filter", "auto", "-",
          "density treatment beside eq. (50): reinit (eq. 53 every reinit_every steps, the "
          "paper), molteni2009 or antuono2010 (delta-SPH density diffusion; antuono2010 is "
          "exact for a linear density, so a resting column stays at rest), none; auto = "
          "antuono2010 under stabilisation = ordered, reinit under paper",
          choices=DENSITY_FILTERS),
    Param("delta", 0.1, "-", "delta of the density diffusion, D = delta h c0 sum ...", 0.0, 1.0),
    Param("shifting", "auto", "-", "particle shifting after each step: none, lind2012 (Lind et "
          "al. 2012, with Taylor-corrected u, v, rho); auto = lind2012 under stabilisation = "
          "ordered, none under paper", choices=SHIFTINGS),
    Param("shifting_a", 6.0, "-", "Lind et al. (2012) coefficient A of D = A h |u|max dt", 0.0, 100.0),
    Param("shifting_region", "cylinder", "-", "shifted particles: cylinder (within 8 dx of the "
          "cylinder's surface) or fluid (everywhere)", choices=SHIFTING_REGIONS),
    Param("shifting_surface", "skip", "-", "particle shifting at the free surface: skip (no "
          "shift where C_a < 0.9) or tangential (the surface detected as sphref.surface does; "
          "on it and near it, lambda_a <= 0.75, only the shift's component along the surface; "
          "docs/choices.md)", choices=("skip", "tangential")),
    Param("mirror_pressure", "hydrostatic", "-",
          "pressure of wall mirrors: hydrostatic (default) or copy (the paper's words)",
          choices=MIRROR_PRESSURES),
    Param("wall_repulsion", "none", "-",
          "a short-range force from each mirror wall: none, or monaghan1994 (Monaghan 1994's "
          "boundary force between a particle and its own mirror image, (r0/r)^12 - (r0/r)^4, "
          "acting closer than wall_repulsion_reach to the wall, D = (c0/10)^2: no particle "
          "reaches the wall line, where its image's pressure no longer pushes it back; "
          "docs/choices.md)", choices=WALL_REPULSIONS),
    Param("wall_repulsion_reach", 0.25, "dx", "wall_repulsion = monaghan1994: the distance from "
          "the wall within which it acts (r0 = 2 reach, the particle-image distance); a fill "
          "must start farther than 0.9 of it", 0.05, 1.0),
    Param("wall_crossing", "reflect", "-",
          "a particle that crosses a mirror wall is reflected back (reflect) or stops the run (stop)",
          choices=WALL_CROSSINGS),
    Param("density_band", 0.2, "-", "the run stops when |rho/rho0 - 1| exceeds this", 1e-4, 1.0),
    Param("reorder_every", 50, "steps", "re-sort particles by cell for memory locality; 0 = never",
          0, 100000),
    Param("threads", AUTO, "-", "numba threads; auto: one below 500 fluid particles "
          "(a parallel region costs about what it saves there), all cores above", 0, 1024,
          auto=int),
    Param("output_dt", 0.1, "s", "interval of snapshots (npz, VTK) and checkpoints", 1e-6, 1e6),
    Param("series_dt", 0.005, "s", "interval of rows in series.csv", 1e-7, 1e6),
    Param("probes", (), "m", "point probes x1, y1, x2, y2, ...: velocity and pressure there in "
          "every series row (sphref.probes)", -1e4, 1e4),
)
SOLVER_DEFAULTS = {p.name: p.default for p in SOLVER_PARAMS}


def ordered(s: dict, has_cylinder: bool) -> bool:
    """Whether the auto terms take the ordered scheme (``stabilisation``; auto: with a cylinder,
    where its fill seeds the disorder, docs/cylinder.md sections 9-10; a scene may declare
    another default, as the resting column declares ordered)."""
    choice = s.get("stabilisation", AUTO)
    return has_cylinder if choice == AUTO else choice == "ordered"


def resolve_filters(s: dict, has_cylinder: bool) -> tuple[str, str]:
    """(density filter, shifting) with ``auto`` resolved by :func:`ordered`: antuono2010 and
    lind2012 under the ordered scheme (docs/choices.md), the paper's eq. (53) and no shifting
    under the paper's."""
    keep = ordered(s, has_cylinder)
    density = s.get("density_filter", "reinit")
    if density == "auto":
        density = "antuono2010" if keep else "reinit"
    shifting = s.get("shifting", "none")
    if shifting == "auto":
        shifting = "lind2012" if keep else "none"
    return density, shifting


# The artificial viscosity of the ordered scheme: the square lattice under a hydrostatic head is
# a linearly unstable equilibrium of the inviscid scheme (docs/cylinder.md section 9), and any
# disorder (a cylinder's fill, a jitter) seeds it; alpha = 0.01 is the value in common use for
# water waves (Crespo et al. 2015, DualSPHysics).  It is a numerical dissipation, not the fluid's
# viscosity: the cylinder stays free-slip for it (cylinder_slip).
ARTIFICIAL_ALPHA = 0.01
PHYSICAL_VISCOSITIES = ("szmidt2014", "szmidt2014_rescaled", "morris1997")


def resolve_viscosity(s: dict, has_cylinder: bool) -> tuple[str, object]:
    """(viscosity, alpha) with ``auto`` resolved by :func:`ordered`: Monaghan's (1992)
    artificial viscosity with alpha = ARTIFICIAL_ALPHA (unless alpha is set) under the ordered
    scheme, none under the paper's."""
    viscosity, alpha = s.get("viscosity", "none"), s.get("alpha", AUTO)
    if viscosity != "auto":
        return viscosity, alpha
    if not ordered(s, has_cylinder):
        return "none", alpha
    return "monaghan1992", ARTIFICIAL_ALPHA if alpha == AUTO else alpha


def cylinder_no_slip(s: dict) -> bool:
    """Whether the viscous term sees a no-slip cylinder (``cylinder_slip``; auto: no slip with
    a physical viscosity, free slip with Monaghan's artificial viscosity; never without a
    viscous term)."""
    viscosity = resolve_viscosity(s, True)[0]
    slip = s.get("cylinder_slip", "auto")
    if viscosity == "none":
        return False
    if slip == "auto":
        return viscosity in PHYSICAL_VISCOSITIES
    return slip == "no"


# Scenes that start from water at rest declare these (sphref.runner.Runner.settle).
def settle_params(default: float) -> tuple:
    return (Param("settle", default, "s", "damped settling before t = 0 (dynamic relaxation of "
                  "the fill into the scheme's discrete balance, docs/choices.md); 0 = the fill "
                  "as built", 0.0, 10.0),
            Param("settle_tau", 0.01, "s", "time constant of the settling's velocity damping "
                  "exp(-dt / settle_tau) per step", 1e-4, 1.0))


# A cylinder can be placed in any scene that declares these (sphref.cylinder).
CYLINDER_PARAMS = (
    Param("cylinder", "none", "-",
          "rigid cylinder boundary: none, marrone2011 (fixed ghost particles, the flume's and "
          "the stream's default, docs/cylinder.md), eq31 (the paper), eq31_extended, adami2012, "
          "monaghan_kajtar2009",
          choices=CYLINDER_METHODS),
    Param("cylinder_x", 0.0, "m", "x of the cylinder's centre", -1e4, 1e4),
    Param("cylinder_y", 0.0, "m", "y of the cylinder's centre", -1e4, 1e4),
    Param("cylinder_d", 0.0, "m", "cylinder diameter D (at least 4 dx when cylinder is not none)",
          0.0, 1e4),
    Param("cylinder_layers", AUTO, "-", "rings of virtual particles; auto: enough to fill one "
          "support", 0, 100, auto=int),
    Param("cylinder_pressure", "surface", "-",
          "pressure of the virtual particles (eq31, marrone2011): surface (sampled, carried "
          "along b), adami (Adami et al. 2012 extrapolation) or balance (the mirror point's "
          "pressure less the normal momentum balance rho (b.n + u_t^2/a) over 2 d)",
          choices=CYLINDER_PRESSURES),
    Param("cylinder_sampling", "mls", "-", "the surface pressure p(theta): mls (linear fit at "
          "the surface), shepard, or carried (mls fit cylinder_carry_depth into the fluid, "
          "carried to the surface by the normal momentum balance)", choices=CYLINDER_SAMPLINGS),
    Param("cylinder_carry_depth", CARRY_DEPTH, "dx", "cylinder_sampling = carried: depth of "
          "the fit into the fluid along the normal (docs/cylinder.md section 8)", 0.25, 4.0),
    Param("cylinder_fill", "rings", "-",
          "fluid near the cylinder at t = 0: rings (concentric rings at a + (l + 1/2) dx, the "
          "image of the virtual rings), packed (the rings and their seam with the lattice "
          "relaxed by particle shifting: fill.pack_near_cylinder) or lattice (the square "
          "lattice cut at the clearance)", choices=CYLINDER_FILLS),
    Param("cylinder_fill_mass", "area", "-",
          "cylinder_fill = rings or packed: the ring particles' volume (mass rho V): area (the "
          "fluid area the removed lattice cells leave around the cylinder, shared by the ring "
          "particles: the fill's mass is rho times its area) or lattice (dx^2, as the lattice's; "
          "the fill before 2026-12-18: 2.6 % too much mass in the resting column at D/dx = 10, "
          "4.3 % too little in the flume at D/dx = 8; docs/cylinder.md section 9)",
          choices=CYLINDER_FILL_MASSES),
    Param("cylinder_slip", "auto", "-",
          "the cylinder in the viscous term: no (no slip: the virtual particles carry the "
          "fluid's velocity reversed; eq31 solves for both components), free (the velocity of "
          "the continuity sum); auto = no with szmidt2014, szmidt2014_rescaled or morris1997, "
          "free with monaghan1992 (an artificial viscosity)", choices=CYLINDER_SLIPS),
    Param("cylinder_clearance", 0.5, "-",
          "cylinder_fill=lattice: lattice fluid closer to the surface than this many dx is "
          "removed at t = 0", 0.0, 2.0),
    Param("cylinder_mk_strength", 0.01, "-",
          "monaghan_kajtar2009: K = strength * c0^2 [m^2/s^2]", 1e-6, 10.0),
)


@dataclass
class Scene:
    """Everything the solver needs: particles, boundaries, physics, active terms, outputs."""

    name: str
    params: dict                 # every resolved parameter (scene's own + solver settings)
    fluid: Fluid
    kernel: Kernel
    walls: list
    box: Box = OPEN
    domain: tuple = (-math.inf, math.inf, -math.inf, math.inf)
    u_max: float = 0.0           # largest expected flow speed [m/s]
    c0: float = 0.0              # resolved sound speed [m/s]
    P0: float = 0.0              # resolved Tait reference pressure [Pa]
    t_end: float = 1.0
    body_force: tuple = (0.0, 0.0)  # b = (bx, by) [m/s^2]; scenes with gravity: (0, -g)
    diagnostics: Callable | None = None   # (fluid, t) -> dict of extra series columns
    body_ramp: Callable | None = None     # b(t) = body_force * body_ramp(t), 0 <= ramp <= 1
    cylinder: Any = None                  # sphref.cylinder.Cylinder, or None
    forcing: Any = None                   # what drives it: a momentum.StreamRamp, a generator.Piston
    notes: list = field(default_factory=list)   # the scene's own set-up in words (scene.toml)
    gauges: tuple = ()                    # x of the wave gauges [m] (series columns eta_<x>)
    refinement: Any = None                # sphref.refinement.Refinement, or None (one size)

    def __post_init__(self):
        if self.refinement is not None:   # refine_motion = material: the roles of the fill
            self.fluid = self.refinement.with_roles(self.fluid)

    @property
    def dx(self) -> float:
        return float(self.params["dx"])


@dataclass
class SceneSpec:
    """A registered scene: its builder and its own parameters."""

    name: str
    build: Callable[..., Scene]
    params: tuple
    doc: str

    def all_params(self) -> dict:
        own = {p.name: p for p in self.params}
        return {**{p.name: p for p in SOLVER_PARAMS if p.name not in own}, **own}

    def resolve(self, overrides: dict) -> dict:
        """Defaults, then ``overrides`` (checked against the declared parameters)."""
        table = self.all_params()
        unknown = sorted(set(overrides) - set(table))
        if unknown:
            raise ValueError(f"scene {self.name!r} has no parameter {unknown[0]!r}; "
                             f"its parameters: {', '.join(sorted(table))}")
        values = {name: p.default for name, p in table.items()}
        for name, value in overrides.items():
            values[name] = table[name].coerce(value)
        return values


def scene(*params: Param):
    """Declare a scene builder with its own parameters (decorator): the builder gets its
    :class:`SceneSpec` as ``.spec``; ``sphref.scenes.SCENES`` lists the registered ones."""
    def deco(fn):
        fn.spec = SceneSpec(fn.__name__, fn, params, (fn.__doc__ or "").strip())
        return fn
    return deco


def lattice_mass(rho: np.ndarray, dx: float) -> np.ndarray:
    """m_b = rho_b V_b with V_b = dx^2 (eq. 14), per unit depth [kg/m]."""
    return rho * dx * dx
