"""``python -m validation.dispersive_wave``: the piston's wave by linear *dispersive* (potential)
theory, against linear long-wave theory, at the flume's gauges.

Linear long-wave theory (``scenes.cylinder_flume.long_wave_elevation``) carries the plate's
velocity unchanged along the basin.  Linear potential theory keeps the dispersion relation
w^2 = g k tanh(k d): each frequency of the plate's displacement X(t) makes a progressive wave of
amplitude F(kd) times its own (the piston wavemaker's height-to-stroke ratio, Dean & Dalrymple,
*Water wave mechanics for engineers and scientists*, 1991, the chapter on wavemaker theory),

    F(kd) = 2 (cosh 2kd - 1) / (sinh 2kd + 2 kd)        (F -> kd for long waves, 2 for deep),

in phase with the plate's velocity, so eta_hat(x, w) = i F(kd) X_hat(w) exp(-i k x) (the
evanescent modes decay as exp(-pi x / d): below 1e-3 at the first gauge, 2.5 d from the plate,
and are left out).  Computed by FFT over a long window (``scenes.cylinder_flume.
dispersive_elevation``, beside long-wave theory: the ``wave_plateau_error_dispersive`` measure
uses it too).  Printed: the plateau ratio of
``plateau_ratio`` (the same rows and definition as the ``wave`` study and the
``wave_plateau_error`` measure) of the dispersive elevation against long-wave theory, per gauge.
"""
from __future__ import annotations

import argparse
import sys

from sphref.generator import Piston
from sphref.scenes.cylinder_flume import dispersive_elevation, plateau_ratio


def main(argv=None) -> int:
    """The flume's own settings (``flume_settings``) with the wave study's small amplitude."""
    from .harness import flume_settings
    ap = argparse.ArgumentParser(prog="python -m validation.dispersive_wave")
    ap.add_argument("--A_m", type=float, default=0.05)
    ap.add_argument("--t-end", type=float, default=1.97)
    ap.add_argument("--gauges", type=float, nargs="+", default=[0.75, 1.5])
    args = ap.parse_args(argv)
    s = flume_settings({"A_m": args.A_m})
    piston = Piston(s["generator"], s["A_m"], s["eta"], s["n"], s["t_d"])
    print("| gauge x [m] | dispersive plateau / long-wave theory's |")
    print("|---|---|")
    for x in args.gauges:
        t, eta = dispersive_elevation(args.t_end, x, piston, s["depth"])
        print(f"| {x:g} | {plateau_ratio(t, eta, x, piston, s['depth'], s['A_m']):.4f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
