"""Worked example: qcar's analyses for a vehicle of your own.

Run from anywhere once qcar is installed::

    python examples/own_vehicle.py              # prints a summary
    python examples/own_vehicle.py --out DIR    # also writes DIR/own_vehicle_basin.png
    python examples/own_vehicle.py --quick      # smaller grids (what the test runs)

The vehicle below is made up (a light car with a softening spring, so the
unforced oscillator has the saddles the Melnikov analysis needs, and a
positively damping MR damper); replace the numbers with yours. Every number
printed is computed by qcar's public API, which evaluates the emitted
``generated/`` modules: nothing here re-types a formula.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from qcar import basins, dde, melnikov, resonance, stability
from qcar.model import Model, dimensionless

# Physical data in SI units, as in Section 2 of the paper (Eq. (1)).
VEHICLE = dict(
    M=320.0,        # quarter-car sprung mass, kg
    k1=18000.0,     # linear spring stiffness, N/m
    k2=-25000.0,    # cubic spring stiffness, N/m^3 (softening: k2 < 0)
    C1=300.0,       # linear damping of the MR damper, N s/m
    C2=20.0,        # cubic damping, N s^3/m^3
    A=0.05,         # road amplitude, m
    Omega0=6.0,     # road frequency, rad/s
)
# Delayed feedback U = sign * (b1 y(t - tau) + b2 y'(t - tau)) in dimensionless units.
GAINS = dict(b1=0.2, b2=-0.3, tau=0.4, feedback_sign=1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="directory for the basin figure (optional)")
    parser.add_argument("--quick", action="store_true", help="small grids, a few seconds")
    args = parser.parse_args(argv)

    # 1. Section 2: physical data -> the dimensionless coefficients of Eq. (5).
    d = dimensionless(**VEHICLE)
    print(f"omega = {d['omega']:.4g} rad/s, lam = {d['lam']:.4g}, alpha = {d['alpha']:.4g}, "
          f"beta = {d['beta']:.4g}; road forcing: Omega = {d['Omega']:.4g}, F0 = {d['F0']:.4g}")
    p = Model.from_physical(**VEHICLE, **GAINS)

    # 2. Section 3: is the equilibrium stable under this feedback?  (rightmost roots of Eq. (9))
    roots = stability.rightmost_roots(p, count=4)
    mu = roots.roots[0]
    verdict = "stable" if mu.real < 0 else "unstable"
    print(f"rightmost root {mu.real:.5f} {mu.imag:+.5f}i (residual {roots.residuals[0]:.1e}): "
          f"the equilibrium is {verdict} under the feedback")

    # 3. Section 4: the Melnikov threshold of horseshoe chaos for this forcing frequency.
    f0c = float(melnikov.critical_forcing(p))
    side = "above" if abs(p.F0) > f0c else "below"
    print(f"Melnikov threshold F0c = {f0c:.5g}; the road forcing F0 = {p.F0:.4g} is {side} it")

    # 4. The DDE itself: the response from rest, its steady amplitude over the last 10 periods.
    period = 2 * math.pi / p.Omega
    t_end = 60 * period
    times = np.linspace(t_end - 10 * period, t_end, 400)
    sol = dde.solve(p, 0.0, 0.0, t_end, sample_times=times, escape_radius=10.0)
    y = sol.samples[:, 0, 0]   # samples[k, trajectory, (y1, y2)]
    print(f"simulated from rest: steady amplitude max|y| = {np.max(np.abs(y)):.4g} "
          f"(escaped: {bool(sol.escaped[0])})")

    # 5. Section 5: the primary resonance near Omega = 1 by multiple scales (sigma = Omega - 1).
    sig = np.linspace(-0.3, 0.3, 13 if args.quick else 121)
    fr = resonance.frequency_response("primary", sig, p)
    peak = np.nanmax(fr.r)
    multivalued = bool(np.any(np.sum(np.isfinite(fr.r), axis=1) > 1))
    fc = resonance.critical_force("primary", p)
    print(f"primary resonance: peak amplitude {peak:.4g} for F0 = {p.F0:.4g}; "
          f"{'multivalued' if multivalued else 'single-valued'} on the sampled detunings; "
          f"critical force F_c = {fc.F_critical:.4g}")
    at_road = resonance.frequency_response("primary", [resonance.detuning("primary", p.Omega)], p)
    r_road = float(np.nanmax(at_road.r))
    print(f"at the road frequency multiple scales predicts amplitude {r_road:.4g}; the simulation above "
          f"gave {np.max(np.abs(y)):.4g} (first-order theory: close when the coefficients are small)")

    # 6. Section 4 numerics: the safe basin and its fractal measures.
    n = 40 if args.quick else 200
    res = basins.safe_basin(p, grid=n, periods=5 if args.quick else 20)
    m = basins.basin_measures(res.safe, res.window)
    print(f"safe basin on a {n} x {n} grid: safe fraction {m['safe_fraction']:.3f}")
    if args.out is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_basins import draw_basin
        from qcar.io import writable_dir

        out = writable_dir(args.out, "--out")
        fig = draw_basin(res, m, title="own vehicle: safe basin")
        print(f"wrote {save_figure(fig, out / 'own_vehicle_basin.png')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
