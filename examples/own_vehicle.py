"""Worked example: qcar's analyses for a vehicle of your own, read from a vehicle file.

Run from anywhere once qcar is installed::

    python examples/own_vehicle.py                          # the hardening car of examples/vehicles/
    python examples/own_vehicle.py --vehicle my-car.toml    # yours (SI units; see docs/vehicle.md)
    python examples/own_vehicle.py --out DIR                # also writes the figures into DIR
    python examples/own_vehicle.py --quick                  # smaller grids (what the test runs)

Every number printed is computed by qcar's public API, which evaluates the
emitted ``generated/`` modules: nothing here retypes a formula. A hardening
spring (k2 > 0, as most real suspensions have) has no saddles, so the
Melnikov analysis does not apply to it — the script says so instead of failing —
and the safe basin's escape radius is the suspension travel.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from qcar import basins, dde, melnikov, resonance, stability
from qcar.vehicle import load

HERE = Path(__file__).resolve().parent
DEFAULT_VEHICLE = HERE / "vehicles" / "hardening.toml"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicle", type=Path, default=DEFAULT_VEHICLE, help="vehicle file (TOML, SI units)")
    parser.add_argument("--out", type=Path, help="directory for the figures (optional)")
    parser.add_argument("--quick", action="store_true", help="small grids, a few seconds")
    args = parser.parse_args(argv)

    # 1. Section 2: the car in SI units -> the dimensionless model of Eq. (5) (time t = omega T; y in metres).
    car = load(args.vehicle)
    d = car.dimensionless()
    p = car.model()
    print(f"{car.source}: omega = {d['omega']:.4g} rad/s; lam = {d['lam']:.4g}, alpha = {d['alpha']:.4g}, "
          f"beta = {d['beta']:.4g}; controller b1 = {d['b1']:.4g}, b2 = {d['b2']:.4g}, tau = {d['tau']:.4g} "
          f"(delay {car.delay} s); road Omega = {d['Omega']:.4g}, F0 = {d['F0']:.4g} m")

    # 2. Section 3: is the equilibrium stable under this feedback?  (rightmost roots of Eq. (9))
    roots = stability.rightmost_roots(p, count=4)
    mu = roots.roots[0]
    print(f"rightmost root {mu.real:.5f} {mu.imag:+.5f}i (residual {roots.residuals[0]:.1e}): the equilibrium is "
          f"{'stable' if mu.real < 0 else 'unstable'}; perturbations decay like exp({mu.real * car.omega:.3g} t/s)")

    # 3. Section 4: the Melnikov threshold, where it applies (a softening spring: lam < 0).
    ok, why = melnikov.applicable(p)
    if ok:
        f0c = float(melnikov.critical_forcing(p))
        print(f"Melnikov threshold F0c = {f0c:.5g}: road amplitude {1e3 * f0c / p.Omega**2:.4g} mm "
              f"(the road's is {1e3 * car.A:.4g} mm)")
    else:
        print(f"Melnikov threshold: not applicable ({why})")

    # 4. The DDE itself: the response to the road from rest, its steady amplitude over the last 10 periods.
    period = 2 * math.pi / p.Omega
    t_end = 60 * period
    times = np.linspace(t_end - 10 * period, t_end, 400)
    sol = dde.solve(p, 0.0, 0.0, t_end, sample_times=times, escape_radius=1.0)
    y = sol.samples[:, 0, 0]   # samples[k, trajectory, (y1, y2)]
    print(f"simulated from rest: steady amplitude {1e3 * np.max(np.abs(y)):.4g} mm "
          f"(escaped: {bool(sol.escaped[0])})")

    # 5. Section 5: the primary resonance by multiple scales at the road frequency (sigma = Omega - 1).
    at_road = resonance.frequency_response("primary", [resonance.detuning("primary", p.Omega)], p)
    print(f"multiple scales predicts {1e3 * float(np.nanmax(at_road.r)):.4g} mm at the road frequency "
          f"({p.Omega * car.omega / (2 * math.pi):.3g} Hz); first order, so close to the simulation only when "
          "the coefficients are small")

    # 6. Section 4 numerics: the safe basin at the road input; a hardening car escapes past its travel.
    travel = car.travel if car.travel is not None else 10 * car.A
    n = 32 if args.quick else 128
    res = basins.safe_basin(p, grid=n, window=(-travel, travel, -travel, travel), periods=5 if args.quick else 20,
                            escape=travel)
    m = basins.basin_measures(res.safe, res.window)
    print(f"safe basin on a {n} x {n} grid within ±{1e3 * travel:.3g} mm: safe fraction {m['safe_fraction']:.3f}")
    if args.out is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_basins import draw_basin
        from qcar.io import writable_dir

        out = writable_dir(args.out, "--out", owned=True)
        fig = draw_basin(res, m, title="own vehicle: safe basin")
        print(f"wrote {save_figure(fig, out / 'own_vehicle_basin.png')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
