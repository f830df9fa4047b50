"""Parameters and conventions: the paper's data, the dimensionless map, the feedback sign.

The physical values are those the paper takes from its ref. [1] (Section 2):
M = 240 kg, k1 = 160 000 N/m, k2 = −300 000 N/m³, C1 = −250 N s/m,
C2 = 25 N s³/m³.  The dimensionless coefficients are *computed* from them by
the generated map of Eqs. (2), (4), (8); nothing here is typed from a result.

Feedback convention: the control force is U = feedback_sign·(b1 y(t−τ) + b2 ẏ(t−τ))
on the right-hand side of Eq. (5).  The printed Eq. (5) has feedback_sign = +1,
the default everywhere.
"""

from __future__ import annotations

import inspect
from dataclasses import asdict, dataclass

from generated import model as _gen
from qcar import validation as check

PAPER_PHYSICAL = {"M": 240.0, "k1": 160_000.0, "k2": -300_000.0, "C1": -250.0, "C2": 25.0}
"""Section 2's suspension data (SI units), from the paper's ref. [1]."""

PRINTED_FEEDBACK_SIGN = 1
"""The sign of U in Eq. (5) as printed."""


def dimensionless(M, k1, k2, C1, C2, A=None, Omega0=None) -> dict:
    """Physical data to the dimensionless coefficients of Eqs. (3)-(8).

    Parameters
    ----------
    M : float
        Body mass, kg (> 0).
    k1 : float
        Linear suspension stiffness, N/m (> 0).
    k2 : float
        Cubic stiffness, N/m³.
    C1, C2 : float
        Linear (N s/m) and cubic (N s³/m³) damping; C1 ≠ 0 because γ = β/α.
    A, Omega0 : float, optional
        Road amplitude (m) and frequency (rad/s); both or neither.

    Returns
    -------
    dict
        ``omega`` (rad/s), ``lam``, ``alpha``, ``beta``, ``gamma``, and with a
        forcing ``Omega`` and ``F0`` (= A Ω²).
    """
    M = check.positive("M", M)
    k1 = check.positive("k1", k1)
    k2 = check.finite("k2", k2)
    C1 = check.finite("C1", C1)
    C2 = check.finite("C2", C2)
    if C1 == 0:
        raise ValueError("C1 must be nonzero (gamma = beta/alpha divides by it)")
    keys = ("omega", "lam", "alpha", "beta", "gamma")
    out = {k: float(v) for k, v in zip(keys, _gen.dimensionless_parameters(M, k1, k2, C1, C2))}
    if (A is None) != (Omega0 is None):
        raise ValueError("give both A and Omega0 for a forcing, or neither")
    if A is not None:
        A = check.finite("A", A)
        Omega0 = check.positive("Omega0", Omega0)
        Om, F = _gen.dimensionless_forcing(M, k1, A, Omega0)
        out.update(Omega=float(Om), F0=float(F))
    return out


def paper_dimensionless() -> dict:
    """The dimensionless coefficients of the paper's vehicle (no forcing)."""
    return dimensionless(**PAPER_PHYSICAL)


@dataclass(frozen=True)
class ModelParameters:
    """Coefficients of Eq. (5), the delayed-feedback model, validated.

    Defaults: the paper's λ, α, β (computed from ``PAPER_PHYSICAL``), no
    feedback, no forcing, Ω = 0.8 (the only frequency Section 4 names), and the
    printed feedback sign +1.
    """

    lam: float | None = None
    alpha: float | None = None
    beta: float | None = None
    b1: float = 0.0
    b2: float = 0.0
    tau: float = 0.0
    F0: float = 0.0
    Omega: float = 0.8
    feedback_sign: int = PRINTED_FEEDBACK_SIGN

    def __post_init__(self):
        paper = paper_dimensionless()
        for key in ("lam", "alpha", "beta"):
            val = getattr(self, key)
            object.__setattr__(self, key, check.finite(key, paper[key] if val is None else val))
        for key in ("b1", "b2", "F0"):
            object.__setattr__(self, key, check.finite(key, getattr(self, key)))
        object.__setattr__(self, "tau", check.nonnegative("tau", self.tau))
        object.__setattr__(self, "Omega", check.positive("Omega", self.Omega))
        object.__setattr__(self, "feedback_sign", check.sign("feedback_sign", self.feedback_sign))

    def as_dict(self) -> dict:
        """All coefficients by name."""
        return asdict(self)

    def rhs_args(self) -> tuple:
        """The parameter tail of ``generated.model.rhs``'s argument list, in its order.

        Read from the generated signature (after the five state arguments
        y1, y2, y1_delayed, y2_delayed, t), so a change of order there cannot
        silently mis-assign a coefficient here.
        """
        names = list(inspect.signature(_gen.rhs).parameters)[5:]
        return tuple(float(getattr(self, n)) for n in names)
