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
and are left out).  Computed by FFT over a long window.  Printed: the plateau ratio of
``plateau_ratio`` (the same rows and definition as the ``wave`` study and the
``wave_plateau_error`` measure) of the dispersive elevation against long-wave theory, per gauge.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from scipy.optimize import brentq

from sphref.generator import Piston
from sphref.scenes.cylinder_flume import plateau_ratio

G = 9.81


def piston_transfer(kd):
    """Dean & Dalrymple's (1991) piston wavemaker: wave height over stroke, 2 (cosh 2kd - 1) /
    (sinh 2kd + 2kd); kd for long waves, 2 in deep water."""
    kd = np.minimum(np.asarray(kd, float), 50.0)      # 2 to round-off beyond
    with np.errstate(invalid="ignore"):
        F = 2.0 * (np.cosh(2 * kd) - 1.0) / (np.sinh(2 * kd) + 2 * kd)
    return np.where(kd > 0.0, F, 0.0)


def wavenumber(w: float, d: float, g: float = G) -> float:
    """The root k of w^2 = g k tanh(k d)."""
    if w <= 0.0:
        return 0.0
    deep, shallow = w * w / g, w / math.sqrt(g * d)
    if deep * d > 20.0:
        return deep
    return brentq(lambda k: g * k * math.tanh(k * d) - w * w, 0.5 * shallow, 2 * (deep + shallow))


def dispersive_elevation(t_end: float, x: float, piston, d: float, g: float = G,
                         window: float = 40.0, n: int = 2 ** 16, dispersive: bool = True):
    """(t, eta) of the progressive wave at x from t = 0 to t_end.  The plate's displacement is
    brought back to rest smoothly after window/2 so that the FFT's period holds it.
    ``dispersive = False`` gives long-wave theory by the same route (a check)."""
    t = np.arange(n) * window / n
    X = piston.displacement(t)
    half = t >= 0.5 * window
    X = np.where(half, X[np.argmax(half)] * np.exp(-((t - 0.5 * window) / 3.0) ** 2), X)
    w = 2 * math.pi * np.fft.rfftfreq(n, window / n)
    if dispersive:
        k = np.array([wavenumber(wi, d, g) for wi in w])
        F = piston_transfer(k * d)
    else:
        k = w / math.sqrt(g * d)
        F = k * d
    eta = np.fft.irfft(1j * F * np.fft.rfft(X) * np.exp(-1j * k * x), n)
    keep = t <= t_end
    return t[keep], eta[keep]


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
