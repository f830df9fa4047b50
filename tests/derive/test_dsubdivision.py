"""derive/dsubdivision.py: the D-subdivision curves of any declared model's quasi-polynomial."""

import numpy as np
import sympy as sp

from derive import declaration, dsubdivision
from derive.stability import derive_section3
from derive.symbols import b1, b2, s, sfb, tau


def test_on_the_papers_quasi_polynomial_the_curves_are_section3s():
    """Eqs. (10) and (12), as derive/stability.py derives them for Eq. (9), from the generic steps."""
    sec3 = derive_section3()
    d = dsubdivision.d_subdivision(sec3.char)
    assert d.static_b1 == sec3.eq10.rhs
    for generic, paper in zip(d.hopf + d.hopf_regular, sec3.hopf + sec3.hopf_regular):
        assert sp.simplify(generic - paper) == 0


def test_the_hopf_curve_is_the_complex_division_of_the_characteristic_equation():
    """A second method: p(i s) = k_y − s² + i c_v s − sfb (b1 + i s b2) e^{−i s τ} = 0 gives
    b1 + i s b2 = sfb (k_y − s² + i c_v s) e^{i s τ} directly (one complex division, no Cramer's rule)."""
    decl = declaration.user_declaration("stiff", {"k": "y", "c": "v", "a3": "y^3", "q": "y*v"})
    fns = {f.name: f for f in dsubdivision.chart_functions(decl)}
    k, c = (cf.symbol for cf in declaration.linear_coefficients(decl))
    rng = np.random.default_rng(3)
    for _ in range(4):
        kv, cv, tv, sign = rng.uniform(-0.5, 1.5), rng.uniform(-0.3, 0.3), rng.uniform(0.1, 3.0), rng.choice([-1, 1])
        for sv in (0.3, 1.1, 2.7):
            z = complex(sign * (1 + kv - sv**2 + 1j * cv * sv) * np.exp(1j * sv * tv))
            at = {s: sv, tau: tv, k: kv, c: cv, sfb: int(sign)}
            hb1, hb2 = (complex(e.subs(at).evalf()) for e in fns["hopf_curve"].outputs)
            assert abs(hb1 - z.real) < 1e-12 and abs(hb2 - z.imag / sv) < 1e-12
        static = float(sp.sympify(fns["static_boundary"].outputs[0]).subs({k: kv, sfb: int(sign)}))
        assert abs(static - sign * (1 + kv)) < 1e-12           # p(0) = k_y − sfb b1
    assert not fns["static_boundary"].outputs[0].has(b2) and not fns["hopf_curve"].outputs[0].has(b1)
