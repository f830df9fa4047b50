"""Section 2: the quarter-car model, derived step by step from Eq. (1).

Every step is a SymPy operation on the previous step's result, and asserts
the identity that makes it a step (jitcdde's ``check()`` habit):

1. Eq. (1), the physical equation of motion with the MR damper force Fh;
2. y = x − x0 and division by M gives Eq. (2);
3. time s = ωt gives Eqs. (3)-(4) (the paper writes the new time s; here t);
4. the control force U = sfb·(b1 y(t−τ) + b2 ẏ(t−τ)) gives Eq. (5);
5. ε = α with γ = β/α, f = F0/α gives Eq. (6) and the state space Eq. (7);
6. γ, 1/α and f in physical quantities give Eq. (8);
7. a physical controller U = sfb·(Kp y(T − T_d) + Kd y'(T − T_d)) (a force on the
   body, N) through the same steps gives the dimensionless gains and delay of Eq. (5)
   (:func:`derive_control`; the paper states only the dimensionless form).

The feedback sign ``sfb`` is a symbol throughout; the printed Eq. (5) is
sfb = +1.  The numeric model (``generated/model.py``) is emitted from the
Eq. (5) form, which stays regular at α = 0.

References
----------
R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16 (2011) 3397.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive import declaration
from derive.cache import persistent
from derive.checks import require
from derive.emit import FunctionSpec
from derive.rederived import Rederived
from derive.symbols import (
    A, B1, B2, B3, C1, C2, F0, M, Kd, Kp, Omega, Omega0, T, Td, alpha, b1, b2, beta,
    eps, f, gamma, k1, k2, lam, omega, sfb, t, tau, y1, y1d, y2, y2d,
)

GENERATED_NAME = "model"

x = sp.Function("x")
y = sp.Function("y")
Y1 = sp.Function("y_1")
Y2 = sp.Function("y_2")


def _at(expr_of_t, arg):
    """``expr_of_t`` (a function of t, possibly a derivative) evaluated at ``arg``."""
    return expr_of_t.subs(t, arg)


def damper_force(rel, rel_dot):
    """MR damper force Fh = k2 u³ + C1 u̇ + C2 u̇³ in the relative motion u (Eq. (1))."""
    return k2 * rel**3 + C1 * rel_dot + C2 * rel_dot**3


@dataclass(frozen=True)
class Section2:
    """The chain of Section 2 results, each a SymPy object.

    Attributes are residuals ``lhs - rhs`` (``== 0`` is the equation) unless
    named otherwise.
    """

    eq1: sp.Expr        # M x'' + k1 (x - x0) + Fh, in x(T)
    eq2: sp.Expr        # y'' + w^2 y + B1 y^3 + B2 y' + B3 y'^3 - F0 sin(W0 T), physical
    eq2_coeffs: dict    # {omega**2, B1, B2, B3, F0} in physical quantities
    eq3: sp.Expr        # dimensionless, in y(t)
    eq4: dict           # {lam, alpha, beta, Omega, F0} in physical quantities
    eq5: sp.Expr        # with delayed feedback, in y(t)
    eq6: sp.Expr        # epsilon form
    eq6_coeffs: dict    # {gamma, f, eps} in terms of alpha, beta, F0
    eq7: tuple          # (y1' - y2, y2' - ...), in y_1(t), y_2(t)
    eq8: dict           # {gamma, 1/alpha, f} in physical quantities
    rhs: tuple          # (dy1, dy2) in plain symbols y1, y2, y1d, y2d, t
    fh: sp.Expr         # damper force in y(T), y'(T)


@persistent
def derive_section2() -> Section2:
    """Derive Eqs. (1)-(8) and assert each step.

    Returns
    -------
    Section2
    """
    # Eq. (1)
    x0 = A * sp.sin(Omega0 * T)
    rel = x(T) - x0
    eq1 = M * sp.diff(x(T), T, 2) + k1 * rel + damper_force(rel, sp.diff(rel, T))

    # Eq. (2): y = x - x0, divide by M, forcing to the right.
    yT = y(T)
    eq2_phys = sp.expand(eq1.subs(x(T), yT + x0).doit() / M)
    forcing = -eq2_phys.subs(yT, 0).doit()      # the part free of y, moved right
    dyT = sp.diff(yT, T)
    eq2_coeffs = {
        omega**2: eq2_phys.coeff(yT, 1),
        B1: eq2_phys.coeff(yT, 3),
        B2: eq2_phys.coeff(dyT, 1),
        B3: eq2_phys.coeff(dyT, 3),
        F0: sp.simplify(forcing / sp.sin(Omega0 * T)),
    }
    lhs2 = (sp.diff(yT, T, 2) + omega**2 * yT + B1 * yT**3 + B2 * sp.diff(yT, T)
            + B3 * sp.diff(yT, T) ** 3)
    eq2 = lhs2 - F0 * sp.sin(Omega0 * T)
    w_phys = {omega: sp.sqrt(k1 / M)}
    require(sp.simplify(eq2_coeffs[omega**2] - k1 / M) == 0)
    coeffs = {k: v for k, v in eq2_coeffs.items() if k != omega**2}
    require(sp.expand(eq2.subs(coeffs).subs(w_phys) - eq2_phys) == 0, "Eq. (2) does not follow from Eq. (1)")
    require(sp.simplify(eq2_coeffs[F0] - A * Omega0**2) == 0)

    # Eqs. (3)-(4): y(T) = Y(omega T); divide by omega^2; write s = omega T as t.
    scaled = eq2.subs(yT, y(omega * T)).doit()
    scaled = sp.expand((scaled / omega**2).subs(T, t / omega).doit())
    eq4 = {
        lam: sp.simplify((B1 / omega**2).subs(eq2_coeffs).subs(w_phys)),
        alpha: sp.simplify((B2 / omega).subs(eq2_coeffs).subs(w_phys)),
        beta: sp.simplify((B3 * omega).subs(eq2_coeffs).subs(w_phys)),
        Omega: Omega0 / omega,
        F0: A * Omega**2,
    }
    yt, yt1, yt2 = y(t), sp.diff(y(t), t), sp.diff(y(t), t, 2)
    eq3 = yt2 + yt + lam * yt**3 + alpha * yt1 + beta * yt1**3 - F0 * sp.sin(Omega * t)
    # the rescaled Eq. (2), with Eq. (4)'s names put in, is Eq. (3) (forcing F0/omega^2 = A Omega^2)
    named = {B1: lam * omega**2, B2: alpha * omega, B3: beta / omega,
             F0: F0 * omega**2, Omega0: Omega * omega}
    require(sp.expand(scaled.subs(named) - eq3) == 0, "Eq. (3) does not follow from Eq. (2)")
    # the dimensionless amplitude is the rescaled dimensional one, A Omega0^2 / omega^2
    amp = -scaled.subs(F0, A * Omega0**2).subs(Omega0, Omega * omega).coeff(sp.sin(Omega * t))
    require(sp.simplify(amp - eq4[F0]) == 0, "Eq. (4)'s F0 = A Omega^2 does not follow")

    # Eq. (5): the control force on the right-hand side, sign sfb.
    U = sfb * (b1 * _at(yt, t - tau) + b2 * _at(yt1, t - tau))
    eq5 = eq3 - U

    # Eq. (6): epsilon = alpha, beta = eps*gamma, F0 = eps*f.
    eq6_coeffs = {gamma: beta / alpha, f: F0 / alpha, eps: alpha}
    eq6 = (yt2 + yt + lam * yt**3
           + eps * (yt1 + gamma * yt1**3 - U / alpha - f * sp.sin(Omega * t)))
    require(sp.simplify(eq6.subs(eq6_coeffs) - eq5) == 0, "Eq. (6) is not Eq. (5) with eps = alpha")

    # Eq. (7): state space y1 = y, y2 = y'.
    Y1t, Y2t = Y1(t), Y2(t)
    state = {yt2: sp.diff(Y2t, t), yt1: Y2t, yt: Y1t,
             _at(yt1, t - tau): Y2(t - tau), _at(yt, t - tau): Y1(t - tau)}
    dy2 = sp.solve(eq6.subs(state), sp.diff(Y2t, t))[0]
    eq7 = (sp.diff(Y1t, t) - Y2t, sp.diff(Y2t, t) - sp.expand(dy2))
    check = sp.expand(eq6.subs(state) - (sp.diff(Y2t, t) - dy2))
    require(sp.simplify(check) == 0)

    # Eq. (8): the epsilon-form coefficients in physical quantities.
    phys = {lam: eq4[lam], alpha: eq4[alpha], beta: eq4[beta]}
    eq8 = {
        gamma: sp.simplify(eq6_coeffs[gamma].subs(phys)),
        1 / alpha: sp.simplify((1 / alpha).subs(phys)),
        f: sp.simplify(eq6_coeffs[f].subs(phys)),
    }
    require(sp.simplify(eq8[gamma] - C2 * k1 / (M * C1)) == 0)

    # The numeric right-hand side, from Eq. (5) (regular at alpha = 0).
    plain = {yt2: sp.Symbol("_ddy"), yt1: y2, yt: y1,
             _at(yt1, t - tau): y2d, _at(yt, t - tau): y1d}
    dy2_num = sp.solve(eq5.subs(plain), sp.Symbol("_ddy"))[0]
    rhs = (y2, sp.expand(dy2_num))
    # the emitted field agrees with the epsilon-form state space of Eq. (7)
    back = {Y1t: y1, Y2t: y2, Y1(t - tau): y1d, Y2(t - tau): y2d}
    field7 = -(eq7[1] - sp.diff(Y2t, t)).subs(back)
    require(sp.simplify(field7.subs(eq6_coeffs) - rhs[1]) == 0)

    # ... and is the model declared in derive/declaration.py (which every analysis and qcar.model read)
    declared = declaration.PAPER.field()
    require(all(sp.expand(a - b) == 0 for a, b in zip(declared, rhs)),
            "the declared model (derive.declaration.PAPER) is not Eq. (5) as derived from Eq. (1)")

    fh = damper_force(yT, sp.diff(yT, T))
    return Section2(eq1=eq1, eq2=eq2, eq2_coeffs=eq2_coeffs, eq3=eq3, eq4=eq4, eq5=eq5,
                    eq6=eq6, eq6_coeffs=eq6_coeffs, eq7=eq7, eq8=eq8, rhs=rhs, fh=fh)


@persistent
def derive_control() -> dict:
    """The dimensionless b1, b2, τ of a physical delayed controller, by the steps of Eqs. (1)-(5).

    The controller acts on the body as a force U(T) = sfb·(Kp y(T − T_d) + Kd y'(T − T_d))
    on the right-hand side of Eq. (1) (y = x − x0, the relative motion the paper feeds
    back).  Dividing by M, putting y(T) = Y(ωT) and dividing by ω² turns it into the U of
    Eq. (5) with delay τ = ωT_d; b1, b2 are read off as the coefficients of Y(t − τ) and
    Y'(t − τ), and the identity is asserted.

    Returns
    -------
    dict
        ``{b1: Kp/k1, b2: Kd ω/k1, tau: ω T_d}`` in physical quantities (ω = √(k1/M)).
    """
    w = sp.sqrt(k1 / M)
    Y = sp.Function("Y")
    # the force per unit mass, as it enters Eq. (2)
    U_phys = sfb * (Kp * y(T - Td) + Kd * sp.Derivative(y(T - Td), T)) / M
    # y(T) = Y(omega T): y(T - Td) = Y(omega T - omega Td), d/dT = omega d/dt; divide by omega^2
    s_ = sp.Symbol("s_", real=True)
    U_scaled = (U_phys.subs(y(T - Td), Y(w * (T - Td))).doit() / w**2)
    # s_ = omega (T - Td), the delayed dimensionless time
    U_scaled = sp.simplify(U_scaled.subs(T, (s_ + w * Td) / w)).doit()
    d0, d1 = sp.symbols("_Y_delayed _Ydot_delayed")
    plain = sp.expand(U_scaled.subs(sp.Derivative(Y(s_), s_), d1).subs(Y(s_), d0))
    require(not plain.has(Y), "the delayed terms were not all recognised")
    got = {b1: sp.simplify(plain.coeff(d0).subs(sfb, 1)), b2: sp.simplify(plain.coeff(d1).subs(sfb, 1)),
           tau: w * Td}
    # the scaled force is Eq. (5)'s U at t - tau with these gains
    require(sp.simplify(plain - sfb * (got[b1] * d0 + got[b2] * d1)) == 0,
            "the physical controller does not map onto Eq. (5)'s U")
    require(sp.simplify(got[b1] - Kp / k1) == 0 and sp.simplify(got[b2] - Kd / sp.sqrt(k1 * M)) == 0)
    return got


def field(feedback_sign=sfb):
    """The DDE vector field (ẏ1, ẏ2) of Eq. (5) in plain symbols.

    Parameters
    ----------
    feedback_sign : sympy expression, default ``sfb``
        Substituted for the feedback sign symbol (use ``1`` for the printed
        convention, or keep the symbol).

    Returns
    -------
    tuple of sympy.Expr
        Functions of y1, y2, y1d = y1(t−τ), y2d = y2(t−τ), t and the parameters.
    """
    return tuple(e.subs(sfb, feedback_sign) for e in derive_section2().rhs)


def _eq(residual):
    return sp.Eq(residual, 0)


def rederived() -> dict[str, Rederived]:
    """Section 2's re-derived entries, in the shapes the printed registry uses."""
    d = derive_section2()
    eq8 = (sp.Eq(gamma, d.eq8[gamma]), sp.Eq(beta, d.eq4[beta]),
           sp.Eq(f, d.eq8[f].subs(F0, A * Omega**2)),
           sp.Eq(f, d.eq8[f]))
    return {
        "eq1": Rederived(_eq(d.eq1), "Eq. (1) with x0 and Fh substituted."),
        "Fh": Rederived(d.fh, "Fh in the relative motion y = x − x0."),
        "eq2": Rederived(
            _eq(d.eq2.subs(d.eq2_coeffs).subs(omega, sp.sqrt(k1 / M))),
            "y = x − x0 substituted into Eq. (1), divided by M.",
        ),
        "eq3": Rederived(_eq(d.eq3), "Eq. (2) with y(T) = y(ωT), divided by ω²."),
        "eq4": Rederived(
            tuple(sp.Eq(k, v.subs(omega, sp.sqrt(k1 / M))) for k, v in d.eq4.items()),
            "Coefficients of the rescaled Eq. (2); the forcing becomes F0/ω² = AΩ².",
        ),
        "eq5": Rederived(_eq(d.eq5), "Eq. (3) plus U = sfb·(b1 y(t−τ) + b2 ẏ(t−τ))."),
        "eq6": Rederived(_eq(d.eq6), "Eq. (5) with ε = α, γ = β/α, f = F0/α."),
        "eq7": Rederived(tuple(_eq(e) for e in d.eq7), "Eq. (6) with y1 = y, y2 = ẏ."),
        "eq8": Rederived(
            eq8,
            "γ = β/α = C2 k1/(M C1) = C2ω²/C1; f = F0/α = MωF0/C1; β = (C2/M)√(k1/M).",
            variants={"the mangled 'b' of Eq. (8) stands for 1/α = Mω/C1, the factor of the feedback "
                      "in Eqs. (6)-(7), not for β": (eq8[0], sp.Eq(beta, d.eq8[1 / alpha]), *eq8[2:])},
        ),
    }


def rhs_jacobians() -> tuple[tuple, tuple]:
    """Derivatives of the field (ẏ1, ẏ2) of Eq. (5), for Newton's method on periodic orbits.

    Returns
    -------
    (state, parameters) : tuple of tuple of sympy.Expr
        ``state``: ∂(ẏ1, ẏ2)/∂(y1, y2, y1(t−τ), y2(t−τ)), row by row (8 entries);
        ``parameters``: ∂(ẏ1, ẏ2)/∂(t, λ, α, β, b1, b2, F0, Ω), row by row (16 entries).
        Each is asserted against the first-order term of the field's expansion along a
        symbolic direction (a different SymPy operation from ``jacobian``).
    """
    fld = sp.Matrix(field())
    return (declaration.checked_jacobian(fld, (y1, y2, y1d, y2d)),
            declaration.checked_jacobian(fld, (t, lam, alpha, beta, b1, b2, F0, Omega)))


def generated_functions() -> list[FunctionSpec]:
    """The numeric evaluators Section 2 emits into ``generated/model.py``."""
    d = derive_section2()
    dy1, dy2 = d.rhs
    state_args = ((y1, "y1"), (y2, "y2"), (y1d, "y1_delayed"), (y2d, "y2_delayed"), (t, "t"))
    par_args = ((lam, "lam"), (alpha, "alpha"), (beta, "beta"), (b1, "b1"), (b2, "b2"),
                (F0, "F0"), (Omega, "Omega"), (sfb, "feedback_sign"))
    u, ud = sp.symbols("u u_dot", real=True)
    fh_plain = damper_force(u, ud)
    pm = {"omega": sp.sqrt(k1 / M), "lam": d.eq4[lam], "alpha": d.eq4[alpha],
          "beta": d.eq4[beta], "gamma": d.eq8[gamma]}
    forcing = {"Omega": Omega0 / sp.sqrt(k1 / M),
               "F0": d.eq4[F0].subs(Omega, Omega0 / sp.sqrt(k1 / M))}
    phys = ((M, "M"), (k1, "k1"), (k2, "k2"), (C1, "C1"), (C2, "C2"))
    control = derive_control()
    jac_state, jac_par = rhs_jacobians()
    return [
        FunctionSpec(
            name="rhs",
            args=state_args + par_args,
            outputs=(dy1, dy2),
            summary="Vector field (dy1/dt, dy2/dt) of the delayed-feedback model.",
            equation="Eq. (5) in the state space of Eq. (7); U = feedback_sign*(b1*y1(t-tau) + b2*y2(t-tau))",
            returns=("dy1/dt", "dy2/dt"),
        ),
        FunctionSpec(
            name="damper_force",
            args=((u, "u"), (ud, "u_dot"), (k2, "k2"), (C1, "C1"), (C2, "C2")),
            outputs=(fh_plain,),
            summary="MR damper force Fh for relative displacement u and velocity u_dot (N).",
            equation="Eq. (1): Fh = k2 (x-x0)^3 + C1 (x'-x0') + C2 (x'-x0')^3",
            returns=("Fh",),
        ),
        FunctionSpec(
            name="dimensionless_parameters",
            args=phys,
            outputs=tuple(pm.values()),
            summary="Physical suspension data to the dimensionless coefficients.",
            equation="Eqs. (2), (4) and (8): omega = sqrt(k1/M), lam = k2/k1, alpha = C1/sqrt(k1 M), "
                     "beta = (C2/M) sqrt(k1/M), gamma = beta/alpha",
            returns=tuple(pm.keys()),
        ),
        FunctionSpec(
            name="dimensionless_forcing",
            args=((M, "M"), (k1, "k1"), (A, "A"), (Omega0, "Omega0")),
            outputs=tuple(forcing.values()),
            summary="Road amplitude A (m) and frequency Omega0 (rad/s) to the dimensionless forcing.",
            equation="Eq. (4): Omega = Omega0/omega, F0 = A Omega^2",
            returns=tuple(forcing.keys()),
        ),
        FunctionSpec(
            name="dimensionless_control",
            args=((M, "M"), (k1, "k1"), (Kp, "Kp"), (Kd, "Kd"), (Td, "delay")),
            outputs=(control[b1], control[b2], control[tau]),
            summary="A physical delayed controller (Kp N/m, Kd N s/m, delay s) to the gains and delay of Eq. (5).",
            equation="Eqs. (1)-(5) with U = sign (Kp y(T - delay) + Kd y'(T - delay)): b1 = Kp/k1, "
                     "b2 = Kd/sqrt(k1 M), tau = delay sqrt(k1/M)",
            returns=("b1", "b2", "tau"),
        ),
        FunctionSpec(
            name="rhs_jacobian",
            args=state_args + par_args,
            outputs=jac_state,
            summary="Jacobian of the vector field of rhs with respect to the current and the delayed state.",
            equation="d(Eq. (5) in the state space of Eq. (7))/d(y1, y2, y1(t-tau), y2(t-tau)), row by row",
            returns=tuple(f"d(dy{i}/dt)/d{v}" for i in (1, 2) for v in ("y1", "y2", "y1_delayed", "y2_delayed")),
        ),
        FunctionSpec(
            name="rhs_parameter_jacobian",
            args=state_args + par_args,
            outputs=jac_par,
            summary="Derivatives of the vector field of rhs with respect to t and the coefficients.",
            equation="d(Eq. (5) in the state space of Eq. (7))/d(t, lam, alpha, beta, b1, b2, F0, Omega), row by row",
            returns=tuple(f"d(dy{i}/dt)/d{v}" for i in (1, 2)
                          for v in ("t", "lam", "alpha", "beta", "b1", "b2", "F0", "Omega")),
        ),
    ]
