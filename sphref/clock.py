"""Where a run stands: the :class:`Clock` that a checkpoint holds and a resume restores."""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np


@dataclass
class Clock:
    """Time and step of a state, the output schedule from it, and the solver's counters and
    kept neighbour list as they were there (so that a resume gives the bits of an
    uninterrupted run)."""

    t: float = 0.0
    step: int = 0
    next_output: float = 0.0    # [s] the next snapshot and checkpoint
    next_series: float = 0.0    # [s] the next series row
    snapshot: int = 0           # the next snapshot's number
    reflections: int = 0        # particles returned across a wall so far
    wall_reflections: np.ndarray | None = None   # the same, per wall (the scene's order)
    rebuilds: int = 0           # neighbour lists rebuilt because they went stale
    cylinder_reflections: int = 0
    hood_t: float | None = None          # where the kept neighbour list was built, if any
    hood_x: np.ndarray | None = None
    hood_y: np.ndarray | None = None
    adapt_x: np.ndarray | None = None    # a refined region's buffers last updated from here
    adapt_y: np.ndarray | None = None    # (Solver.adapt_ref)
    end_t: float | None = None  # the run landed on end_t by a shortened step from this state
    settled: bool = False       # the settling before t = 0 is done (Runner.settle) ...
    settle_steps: int = 0       # ... in this many damped steps,
    settle_speed: float = 0.0   # ... leaving this largest speed [m/s]

    def as_dict(self) -> dict:
        """The fields that are set, as the checkpoint file stores them."""
        return {f.name: getattr(self, f.name) for f in fields(self)
                if getattr(self, f.name) is not None}

    @classmethod
    def from_dict(cls, d: dict) -> "Clock":
        """A clock read from a checkpoint (older checkpoints lack the later fields)."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"a checkpoint's clock has unknown fields {unknown}: written by "
                             f"another version of sphref?")
        return cls(**d)
