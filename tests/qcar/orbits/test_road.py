"""Continuation with a road input (F0 = A Ω² follows Ω): every point is an orbit of its own car and road."""

import numpy as np
import pytest

from qcar.errors import InputError
from qcar.model import Model
from qcar.orbits import continue_orbit, frequency_response, solve_orbit
from qcar.studies.resonance import figure_model


def test_linear_road_response_is_the_closed_form_at_every_point():
    """λ = β = 0: |y| = A Ω²/|1 − Ω² + iαΩ − s(b1 + iΩ b2) e^{−iΩτ}| along the whole branch."""
    A = 0.05
    m = Model(lam=0.0, beta=0.0, alpha=0.1, b1=0.3, b2=0.8, tau=0.7, F0=A * 0.5**2, Omega=0.5, feedback_sign=-1)
    br = continue_orbit(solve_orbit(m), "Omega", 0.5, 2.0, points=30, stability=False, road=True)
    assert br.end == "range" and len(br.points) > 10
    s = m.feedback_sign
    for bp in br.points:
        W = bp.parameter
        assert bp.orbit.model.F0 == pytest.approx(A * W**2, rel=1e-12)
        H = A * W**2 / (1 - W**2 + 1j * m.alpha * W - s * (m.b1 + 1j * W * m.b2) * np.exp(-1j * W * m.tau))
        assert bp.orbit.amplitude("primary") == pytest.approx(abs(H), rel=1e-9)


def test_nonlinear_road_points_resolve_on_their_own_and_differ_from_fixed_force():
    A = 0.2
    base = figure_model(0.4)
    resp = frequency_response(base, "primary", 0.6, 1.4, road_amplitude=A, density=20, simulate=0, seeds=5)
    pts = [bp for br in resp.branches for bp in br.points]
    assert pts and resp.residual_max < 1e-8
    for bp in pts[:: max(1, len(pts) // 8)]:
        car = base.replace(Omega=bp.parameter, F0=A * bp.parameter**2)
        again = solve_orbit(car, bp.orbit)                 # Newton from the point at the car's own coefficients
        assert np.max(np.abs(again.resampled(bp.orbit.nodes).values - bp.orbit.values)) < 1e-7
    fixed = frequency_response(base.replace(F0=A), "primary", 0.6, 1.4, density=20, simulate=0, seeds=5,
                               stability=False)
    lo_road = min(bp.orbit.amplitude("primary") for bp in pts if bp.parameter < 0.7)
    lo_fixed = min(bp.orbit.amplitude("primary") for br in fixed.branches for bp in br.points if bp.parameter < 0.7)
    assert lo_road < 0.6 * lo_fixed    # F0 = A Ω² is about half of A at Ω ≈ 0.65


def test_road_needs_the_frequency_as_parameter():
    m = figure_model(0.4).replace(F0=0.01)
    with pytest.raises(InputError, match="Omega"):
        continue_orbit(solve_orbit(m), "F0", 0.0, 0.1, road=True)
