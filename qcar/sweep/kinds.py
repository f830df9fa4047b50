"""The sweep kinds qcar registers: melnikov (F0c), stability (rightmost root), basin (safe-basin measures),
lyapunov (the largest Lyapunov exponent of one trajectory), road (ride comfort and travel on an ISO 8608 road,
an ensemble of realisations per point: ``qcar.road``).

Each point function builds one :class:`qcar.model.Model` from the point's
parameters and calls the solver; solvers are imported inside the functions,
so registering the kinds (and ``qcar --help``) imports none of them.
"""

from __future__ import annotations

import numpy as np

from generated import declaration as _declaration
from qcar import conventions
from qcar import validation as check
from qcar.errors import InputError
from qcar.sweep.spec import Param, SweepKind, register_kind


def _paper(key: str):
    def default():
        from qcar.model import paper_dimensionless

        return paper_dimensionless()[key]
    return default


def _nonzero(name, v):
    if v == 0:
        raise InputError(f"{name} must be nonzero (γ = β/α and 1/α enter Eq. (14)), got 0")
    return v


def _basin_grid(name, v):
    """N >= 8 points per side (the basin measures need boxes of 1, 2, 4 and 8 pixels)."""
    return check.integer_at_least(name, v, 8)


def _lam_negative(name, v):
    return check.negative(name, v, " (the heteroclinic cycle of Section 4 needs λ < 0)")


_DOMAIN_CHECK = {"real": None, "nonnegative": check.nonnegative, "positive": check.positive, "sign": None}


def _declared(name: str, check=None, help=None) -> Param:
    """The sweep parameter of the declared model coefficient ``name`` (generated/declaration.py): its help
    (or ``help``), default (the paper's car where the declaration says so), domain check (or ``check``) and
    axis label."""
    row = next(r for r in _declaration.COEFFICIENTS if r["name"] == name)
    default = _paper(name) if row["default"] is None else (
        int(row["default"]) if row["domain"] == "sign" else row["default"])
    help_ = (help or row["help"]) + (" (default: the paper's)" if row["default"] is None else "")
    return Param(name, default, help_, type="sign" if row["domain"] == "sign" else "float",
                 check=check or _DOMAIN_CHECK[row["domain"]], symbol=row["latex"])


def _model_params(*, lam_check=None, alpha_check=None):
    return (_declared("lam", lam_check), _declared("alpha", alpha_check), _declared("beta"))


_GAINS = (_declared("b1"), _declared("b2"))
_TAU = _declared("tau")
_OMEGA = _declared("Omega")
_SIGN = _declared("feedback_sign")


def _scalar(v) -> float:
    """A measure as a float: basin_measures may give a float or a dict with a "value" key."""
    if isinstance(v, dict):
        v = v.get("value")
    return float("nan") if v is None else float(v)


def _model(p: dict, **fixed):
    """The model of one grid point: a :class:`qcar.model.Model` from the keys of ``p`` that are its coefficients,
    or, when ``p`` carries a declaration (``"_model"``, a sweep of a declared model), that model."""
    if "_model" in p:
        from qcar.models import declared_model

        return declared_model(p["_model"], p, **fixed)
    from qcar.model import COEFFICIENTS, Model

    kw = {k: p[k] for k in COEFFICIENTS if k in p}
    kw.update(fixed)
    return Model(**kw)


def melnikov_value(p: dict) -> dict:
    """F0c, the Melnikov threshold of Eq. (14), at one point (``qcar.melnikov.critical_forcing``)."""
    from qcar.melnikov import critical_forcing, declared_threshold

    model = _model(p)
    if model.declared:      # along the saddle connections of its conservative part (qcar.melnikov)
        return {"F0c": float(declared_threshold(model).F0c)}
    return {"F0c": float(critical_forcing(model))}


def melnikov_check(p: dict) -> None:
    """Refuse, before any work, a declared model whose conservative part has no saddle connection there."""
    model = _model(p)
    if model.declared:
        from qcar.melnikov import declared_applicable

        ok, why = declared_applicable(model)
        if not ok:
            raise InputError(f"the Melnikov threshold does not apply: {why}")


def stability_value(p: dict) -> dict:
    """The rightmost characteristic root of Eq. (9) at one point (``qcar.stability.rightmost_roots``).

    Asks for ``count=1`` (the rightmost root, or pair): that is all the sweep
    reports, and asking for more would make the convergence of roots far to the
    left a condition (with the default count = 6 the root finder gives up at
    b1 = 4.4e-16, b2 = 0, τ = 0.4, a point ``linspace(-2.4, 2.1, 46)`` produces).
    """
    from qcar.stability import rightmost_roots

    res = rightmost_roots(_model(p), count=1)
    mu = complex(np.asarray(res.roots)[0])
    return {"rightmost_real": mu.real, "rightmost_frequency": abs(mu.imag)}


def basin_cost(p: dict):
    """(bytes, minutes) of the basin at one grid point (``qcar.limits``)."""
    import math

    from qcar import dde, limits

    h, m = dde.grid_step(p["tau"], p["step"])
    n = p["grid"] ** 2
    t_end = p["periods"] * 2 * math.pi / p["Omega"]
    tile, _ = limits.dde_cost(min(n, 65536), t_end, h, m)
    _, minutes = limits.dde_cost(n, t_end, h, m)
    return 9.0 * n + tile, minutes


def basin_check(p: dict) -> None:
    """Refuse, before any work, a point ``basin_value`` would refuse: its model, or no escape radius for it."""
    from qcar.basins import default_escape

    model = _model(p)
    if p["escape"] is None:
        default_escape(model)


def basin_value(p: dict) -> dict:
    """Safe-basin fraction and dimensions of Section 4 at one point (``qcar.basins``)."""
    from qcar.basins import basin_measures, safe_basin

    window = None if p["window"] is None else tuple(p["window"])
    res = safe_basin(_model(p), grid=p["grid"], window=window, periods=p["periods"], escape=p["escape"],
                     progress=False, step=p["step"])
    m = basin_measures(res.safe, window=res.window)
    return {k: _scalar(m.get(k)) for k in
            ("safe_fraction", "dimension_safe_set", "dimension_boundary", "uncertainty_exponent")}


register_kind(SweepKind(
    name="melnikov",
    summary="Melnikov threshold F0c (Eq. (14)) over two of τ, Ω, b1, b2, λ, α, β",
    params=(_TAU, _OMEGA) + _GAINS + _model_params(lam_check=_lam_negative, alpha_check=_nonzero) + (_SIGN,),
    axes=("tau", "Omega", "b1", "b2", "lam", "alpha", "beta"),
    outputs=("F0c",),
    value=melnikov_value,
    check=melnikov_check,
    default_tile=16,
    declared=True,
    terms=("lam", "alpha", "beta"),
    labels={"F0c": "$F_{0c}$ (Eq. (14))"},
))

register_kind(SweepKind(
    name="stability",
    summary="rightmost characteristic root (Eq. (9)) over two of b1, b2, τ, α",
    params=_GAINS + (_TAU, _declared("alpha"), _SIGN),
    axes=("b1", "b2", "tau", "alpha"),
    outputs=("rightmost_real", "rightmost_frequency"),
    value=stability_value,
    default_tile=8,
    declared=True,
    terms=("alpha",),
    labels={"rightmost_real": r"max Re $\mu$ (Eq. (9))", "rightmost_frequency": r"|Im $\mu$| of the rightmost root"},
    levels={"rightmost_real": 0.0},
))

register_kind(SweepKind(
    name="basin",
    summary="safe-basin fraction and fractal dimensions (Section 4) over two of τ, F0, b1, b2, Ω",
    params=(_TAU, _declared("F0", help="forcing amplitude F0 (as in qcar basin; Figs. 7-12 use 0.2624-0.66)"),
            _OMEGA) + _GAINS + _model_params() + (
        _SIGN,
        Param("grid", conventions.DEFAULT_BASIN_GRID,
              "initial conditions per side of each basin (default: qcar basin's)", type="int",
              check=_basin_grid),
        Param("window", list(conventions.DEFAULT_WINDOW),
              "initial-condition window Y1MIN Y1MAX Y2MIN Y2MAX (default: qcar basin's)", type="window"),
        Param("periods", conventions.DEFAULT_PERIODS,
              "forcing periods 2π/Ω integrated per initial condition (default: qcar basin's)",
              check=check.positive),
        Param("escape", None,
              "escape radius on |y1| (default: qcar basin's rule, none = that rule)", type="optional_float",
              check=check.positive),
        Param("step", None,
              "RK4 step (default: qcar basin's, none = qcar.dde's)", type="optional_float", check=check.positive),
    ),
    axes=("tau", "F0", "b1", "b2", "Omega"),
    outputs=("safe_fraction", "dimension_safe_set", "dimension_boundary", "uncertainty_exponent"),
    value=basin_value,
    cost=basin_cost,
    check=basin_check,
    default_tile=1,
    declared=True,
    terms=("lam", "alpha", "beta"),
    labels={"safe_fraction": "safe-basin fraction", "dimension_safe_set": "box dimension of the safe set",
            "dimension_boundary": "box dimension of the basin boundary",
            "uncertainty_exponent": "uncertainty exponent"},
))


def lyapunov_cost(p: dict):
    """(bytes, minutes) of the Lyapunov exponent at one grid point (``qcar.lyapunov.cost``)."""
    from qcar.lyapunov import cost

    return cost(1, p["t_end"], p["tau"], p["step"], p["blocks"])


def lyapunov_check(p: dict) -> None:
    """Refuse, before any work, a point ``lyapunov_value`` would refuse: its run or its model.

    The run is checked at the nominal step, the largest any delay is given (``qcar.dde.grid_step``), so
    it has the fewest steps to measure of any τ on the grid.
    """
    from qcar import dde
    from qcar.lyapunov import measured_steps

    h, _ = dde.grid_step(0.0, p["step"])
    measured_steps(p["t_end"], p["transient"], p["blocks"], h)
    _model(p)


def lyapunov_value(p: dict) -> dict:
    """The largest Lyapunov exponent of the trajectory from (y1, y2) at one point (``qcar.lyapunov``)."""
    from qcar.lyapunov import largest_lyapunov

    res = largest_lyapunov(_model(p), p["y1"], p["y2"], p["t_end"], transient=p["transient"], blocks=p["blocks"],
                           renormalize=p["renormalize"], step=p["step"], escape_radius=p["escape"])
    return {"lyapunov_max": float(res.exponent[0]), "ci_low": float(res.ci[0, 0]), "ci_high": float(res.ci[0, 1]),
            "escaped": float(res.escaped[0])}


register_kind(SweepKind(
    name="lyapunov",
    summary="largest Lyapunov exponent of one trajectory of Eq. (5) over two of F0, Ω, b1, b2, τ, α, λ, β, y1, y2",
    params=(_TAU, _declared("F0"), _OMEGA) + _GAINS + _model_params() + (
        _SIGN,
        Param("y1", 0.1, "initial displacement y1(0) (constant history)", symbol="$y_1(0)$"),
        Param("y2", 0.0, "initial velocity y2(0)", symbol="$y_2(0)$"),
        Param("t_end", 2000.0, "run length of each trajectory", check=check.positive),
        Param("transient", None, "time discarded first (none: t_end/5)", type="optional_float",
              check=check.nonnegative),
        Param("blocks", 10, "blocks of the confidence interval (>= 2)", type="int",
              check=lambda name, v: check.integer_at_least(name, v, 2)),
        Param("renormalize", 1.0, "time between renormalisations of the tangent", check=check.positive),
        Param("step", None, "RK4 step (none: qcar.dde's)", type="optional_float", check=check.positive),
        Param("escape", None, "escape radius on |y1| (none: 2 sqrt(-1/lam) for lam < 0, else no radius)",
              type="optional_float", check=check.positive),
    ),
    axes=("F0", "Omega", "b1", "b2", "tau", "alpha", "lam", "beta", "y1", "y2"),
    outputs=("lyapunov_max", "ci_low", "ci_high", "escaped"),
    value=lyapunov_value,
    default_tile=8,
    declared=True,
    terms=("lam", "alpha", "beta"),
    cost=lyapunov_cost,
    check=lyapunov_check,
    labels={"lyapunov_max": "largest Lyapunov exponent", "ci_low": "95 % interval, low end",
            "ci_high": "95 % interval, high end", "escaped": "escaped (1) or bounded (0)"},
    levels={"lyapunov_max": 0.0},
))


# ---------------------------------------------------------------------------------------------- road (issue 24)

def _paper_omega():
    from qcar.conventions import PAPER_PHYSICAL
    from qcar.model import dimensionless

    return dimensionless(**PAPER_PHYSICAL)["omega"]


def _road_args(p: dict):
    """(model, ω, road) of one road point: the model from its coefficients, ω in rad/s, the road from G_d(n0)."""
    from qcar import road

    return _model(p), float(p["omega_n"]), road.Road(Gd_n0=p["Gd_n0"], waviness=p["waviness"])


def road_cost(p: dict):
    """(bytes, minutes) of the ensemble at one grid point (``qcar.road.cost``)."""
    from qcar import road

    model, omega, rd = _road_args(p)
    h, _ = road.car_step(model, omega, rd, p["speed"])
    return road.cost(p["realisations"], p["duration"], road.WARMUP_RANGE_S[1], omega, h)


def road_check(p: dict) -> None:
    """Refuse, before any work, a point ``road_value`` would refuse (its model, its road)."""
    _road_args(p)


def road_value(p: dict) -> dict:
    """Ride comfort and travel of an ensemble of ISO 8608 road realisations at one point (``qcar.road.simulate``)."""
    from qcar import road

    model, omega, rd = _road_args(p)
    s = road.simulate(model, omega, rd, p["speed"], realisations=p["realisations"], duration=p["duration"],
                      seed=p["seed"], travel=p["travel"], quiet=True).summary()
    lin = s["linear"] or {}
    return {"a_w_rms_m_s2": s["a_w_rms_m_s2"], "a_w_ci_low": s["a_w_rms_ci"][0], "a_w_ci_high": s["a_w_rms_ci"][1],
            "travel_rms_m": s["travel_rms_m"], "exceedance_fraction": s["exceedance_fraction"],
            "escaped_fraction": s["escaped_fraction"],
            "linear_a_w_rms_m_s2": float(lin.get("a_w_rms_m_s2", float("nan")))}


register_kind(SweepKind(
    name="road",
    summary="ride comfort a_w (ISO 2631-1) and travel on an ISO 8608 road (qcar road) over two of speed, τ, b1, b2, "
            "α, G_d(n0)",
    params=(Param("speed", 20.0, "driving speed, m/s", check=check.positive, symbol="speed (m/s)"),
            Param("Gd_n0", 256e-6, "the road's G_d(n0) at n0 = 0.1 cycle/m, m^3 (ISO 8608 class C: 256e-6)",
                  check=check.positive, symbol="$G_d(n_0)$ (m³)"),
            Param("waviness", 2.0, "the waviness w of G_d(n) = G_d(n0)(n/n0)^-w", check=check.positive),
            Param("omega_n", _paper_omega, "the car's natural frequency sqrt(k1/M), rad/s (the unit of model time; "
                  "default: the paper's car's; qcar params --vehicle FILE prints yours)", check=check.positive),
            _TAU) + _GAINS + _model_params() + (
        _SIGN,
        Param("realisations", 20, "road realisations per point (>= 2)", type="int",
              check=lambda name, v: check.integer_at_least(name, v, 2)),
        Param("duration", 30.0, "seconds of road analysed per realisation", check=check.positive),
        Param("seed", 0, "seed of the random phases", type="int",
              check=lambda name, v: check.integer_at_least(name, v, 0)),
        Param("travel", 0.1, "the travel limit |y|, m", check=check.positive),
    ),
    axes=("speed", "tau", "b1", "b2", "alpha", "Gd_n0"),
    outputs=("a_w_rms_m_s2", "a_w_ci_low", "a_w_ci_high", "travel_rms_m", "exceedance_fraction", "escaped_fraction",
             "linear_a_w_rms_m_s2"),
    value=road_value,
    cost=road_cost,
    check=road_check,
    default_tile=2,
    labels={"a_w_rms_m_s2": "$a_w$ (m/s², ISO 2631-1 $W_k$)", "a_w_ci_low": "95 % interval of $a_w$, low end",
            "a_w_ci_high": "95 % interval of $a_w$, high end", "travel_rms_m": "RMS travel (m)",
            "exceedance_fraction": "fraction of time beyond the travel", "escaped_fraction": "escaped fraction",
            "linear_a_w_rms_m_s2": "$a_w$ by the linear theory (m/s²)"},
))
