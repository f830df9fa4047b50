"""Section 2 as printed: the model, Eqs. (1)-(8) and the damper force Fh."""

import sympy as sp

from derive.printed import Printed
from derive.symbols import (
    A, B1, B2, B3, C1, C2, F0, M, Omega, Omega0, T, alpha, b1, b2, beta,
    eps, f, gamma, k1, k2, lam, omega, t, tau,
)

x = sp.Function("x")
y = sp.Function("y")
Y1 = sp.Function("y_1")
Y2 = sp.Function("y_2")

_x0 = A * sp.sin(Omega0 * T)
_rel = x(T) - _x0
_Fh = k2 * _rel**3 + C1 * sp.diff(_rel, T) + C2 * sp.diff(_rel, T) ** 3

_W = {omega: sp.sqrt(k1 / M), B1: k2 / M, B2: C1 / M, B3: C2 / M}


def _yd(n, arg):
    """n-th derivative of y(t) evaluated at ``arg``."""
    if n == 0:
        return y(arg)
    return sp.diff(y(t), t, n).subs(t, arg)


ENTRIES = [
    Printed(
        id="eq1",
        section="2",
        title="Equation of motion with the MR damper force",
        printed=sp.Eq(M * sp.diff(x(T), T, 2) + k1 * _rel + _Fh, 0),
        reading="x0 = A sin(Ω0 T) and Fh = k2(x−x0)³ + C1(ẋ−ẋ0) + C2(ẋ−ẋ0)³ substituted as printed beside Eq. (1).",
    ),
    Printed(
        id="Fh",
        section="2",
        title="Hysteretic damper force Fh in the relative motion",
        printed=k2 * y(T) ** 3 + C1 * sp.diff(y(T), T) + C2 * sp.diff(y(T), T) ** 3,
        reading="Fh written in y = x − x0, as used for Fig. 2.",
    ),
    Printed(
        id="eq2",
        section="2",
        title="Relative-motion equation, y = x − x0",
        printed=sp.Eq(
            sp.diff(y(T), T, 2) + omega**2 * y(T) + B1 * y(T) ** 3
            + B2 * sp.diff(y(T), T) + B3 * sp.diff(y(T), T) ** 3,
            F0 * sp.sin(Omega0 * T),
        ),
        reading="Definitions printed beside it (ω² = k1/M, B1 = k2/M, B2 = C1/M, B3 = C2/M, F0 = AΩ0²) are part of the statement and substituted before judging; the paper's t here is dimensional time, written T.",
        where={**_W, F0: A * Omega0**2},
    ),
    Printed(
        id="eq3",
        section="2",
        title="Dimensionless equation of motion, time s = ωt",
        printed=sp.Eq(
            _yd(2, t) + y(t) + lam * y(t) ** 3 + alpha * _yd(1, t) + beta * _yd(1, t) ** 3,
            F0 * sp.sin(Omega * t),
        ),
        reading="The paper's dimensionless time s is written t; F0 is the dimensionless amplitude AΩ² of Eq. (4).",
    ),
    Printed(
        id="eq4",
        section="2",
        title="Dimensionless parameters",
        printed=(
            sp.Eq(F0, A * Omega**2),
            sp.Eq(lam, B1 / omega**2),
            sp.Eq(lam, k2 / k1),
            sp.Eq(alpha, B2 / omega),
            sp.Eq(alpha, C1 / sp.sqrt(k1 * M)),
            sp.Eq(beta, B3 * omega),
            sp.Eq(beta, C2 / M * sp.sqrt(k1 / M)),
            sp.Eq(Omega, Omega0 / omega),
        ),
        reading="Each '=' of the printed chains is one equation; B1, B2, B3, ω take the definitions printed with Eq. (2).",
        where=_W,
    ),
    Printed(
        id="eq5",
        section="2",
        title="Equation of motion with delayed feedback (the DDE)",
        printed=sp.Eq(
            _yd(2, t) + y(t) + lam * y(t) ** 3 + alpha * _yd(1, t) + beta * _yd(1, t) ** 3,
            b1 * y(t - tau) + b2 * _yd(1, t - tau) + F0 * sp.sin(Omega * t),
        ),
        reading="U = (b1 y(t − τ) + b2 ẏ(t − τ)) on the right-hand side: feedback sign +1.",
    ),
    Printed(
        id="eq6",
        section="2",
        title="ε-form with ε = α",
        printed=sp.Eq(
            _yd(2, t) + y(t) + lam * y(t) ** 3
            + eps * (
                _yd(1, t) + gamma * _yd(1, t) ** 3
                - (b1 * y(t - tau) + b2 * _yd(1, t - tau)) / alpha
                - f * sp.sin(Omega * t)
            ),
            0,
        ),
        reading="The printed y(T − τ) is read as y(t − τ) (T is not a time scale here); ε = α, γ and f as in Eq. (8).",
    ),
    Printed(
        id="eq7",
        section="2",
        title="State-space form",
        printed=(
            sp.Eq(sp.diff(Y1(t), t), Y2(t)),
            sp.Eq(
                sp.diff(Y2(t), t),
                -Y1(t) - lam * Y1(t) ** 3
                + eps * (
                    -Y2(t) - gamma * Y2(t) ** 3
                    + (b1 * Y1(t - tau) + b2 * Y2(t - tau)) / alpha
                    + f * sp.sin(Omega * t)
                ),
            ),
        ),
        reading="As printed, with ε = α and γ, f from Eq. (8).",
    ),
    Printed(
        id="eq8",
        section="2",
        title="Coefficients of the ε-form",
        printed=(
            sp.Eq(gamma, C2 * omega**2 / C1),
            sp.Eq(beta, M * omega / C1),
            sp.Eq(f, M * omega * A * Omega**2 / C1),
            sp.Eq(f, M * omega * F0 / C1),
        ),
        reading="The left-hand glyphs are mangled; read with the glyph table: 'c' = γ and 'b' = β. (Mω/C1 is 1/α, the factor of the feedback in Eqs. (6)-(7); the verifier judges the literal reading.) ω = √(k1/M).",
        where={omega: sp.sqrt(k1 / M)},
    ),
]
