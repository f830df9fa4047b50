"""The model object: the coefficients of Eq. (5), validated once, passed to every solver.

Eq. (5), in the state space of Eq. (7):

    y'' + y + λ y³ + α y' + β y'³ = U + F0 sin(Ω t),
    U = s·(b1 y(t − τ) + b2 y'(t − τ)),

with time and delay dimensionless (t = ω T, τ = ω·delay, ω = √(k1/M)) and y in
metres.  :class:`Model` holds λ, α, β, b1, b2, τ, F0, Ω and the feedback sign s;
every solver in qcar takes one ``Model`` plus its own numerical arguments.
The physical → dimensionless map of Section 2 (Eqs. (2), (4), (8)) is
:func:`dimensionless`, evaluated by the generated map, never retyped.

Generated evaluators are called through :func:`call`, which binds their
arguments *by name* from the model (their signatures come from an explicit
parameter list in derive/), so no hand-ordered argument list can mis-assign a
coefficient.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from generated import declaration as _declaration
from generated import melnikov as _gen_melnikov
from generated import model as _gen_model
from qcar import conventions
from qcar import validation as check
from qcar.errors import InputError

__all__ = ["Model", "DeclaredModel", "ModelSpec", "dimensionless", "paper_dimensionless", "call", "COEFFICIENTS",
           "TERM_COEFFICIENTS", "coefficient", "returned_names"]

DECLARED = {row["name"]: row for row in _declaration.COEFFICIENTS}
"""The declared coefficients by name (``generated/declaration.py``, emitted from derive/declaration.py): each
one's symbol, LaTeX, help text, domain, default, unit, physical meaning and command-line option."""

COEFFICIENTS = tuple(DECLARED)
"""The fields of :class:`Model`: the declared terms' coefficients, then b1, b2, τ, F0, Ω and the feedback sign."""

TERM_COEFFICIENTS = tuple(row["coefficient"] for row in _declaration.TERMS)
"""The coefficients of Eq. (5)'s declared terms (λ, α, β), in the declared order."""

MAX_COEFFICIENT = _declaration.MAX_COEFFICIENT
"""Largest magnitude of any coefficient (τ and Ω included): the model is dimensionless, its coefficients are
O(1) for any vehicle, and beyond this their cubes and products overflow the solvers' arithmetic."""

_DOMAIN_CHECK = {"real": check.finite, "nonnegative": check.nonnegative, "positive": check.positive,
                 "sign": check.sign}


def coefficient(name: str) -> dict:
    """The declared coefficient ``name`` (its row of ``generated/declaration.py``)."""
    try:
        return DECLARED[name]
    except KeyError:
        raise InputError(f"the model has no coefficient {name!r}; its coefficients are "
                         f"{', '.join(COEFFICIENTS)}") from None


def dimensionless(M, k1, k2, C1, C2, A=None, Omega0=None) -> dict:
    """Physical data to the dimensionless coefficients of Eqs. (3)-(8).

    Parameters
    ----------
    M : float
        Body mass, kg (> 0).
    k1 : float
        Linear suspension stiffness, N/m (> 0).
    k2 : float
        Cubic stiffness, N/m³ (either sign: < 0 softening, > 0 hardening).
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
        raise InputError("C1 must be nonzero (gamma = beta/alpha divides by it)")
    physical = {"M": M, "k1": k1, "k2": k2, "C1": C1, "C2": C2}
    out = _mapped(_gen_model.dimensionless_parameters, returned_names(_gen_model.dimensionless_parameters), physical)
    if (A is None) != (Omega0 is None):
        raise InputError("give both A and Omega0 for a forcing, or neither")
    if A is not None:
        physical.update(A=check.finite("A", A), Omega0=check.positive("Omega0", Omega0))
        out.update(_mapped(_gen_model.dimensionless_forcing, returned_names(_gen_model.dimensionless_forcing),
                           physical))
    if out["omega"] == 0:
        raise InputError(f"M = {M:g}, k1 = {k1:g} give omega = 0: the physical data are out of the range "
                         "floating point can map")
    return out


def _mapped(fn, keys, physical) -> dict:
    """``fn`` (a generated Section 2 map) at the ``physical`` values it takes, its results by ``keys``.

    Evaluated in numpy float64 with overflow, division by zero and invalid operations raising: an
    intermediate that overflows can leave a finite but wrong result (M = 1e308 makes M^(3/2) infinite and
    beta = C2 sqrt(k1) / M^(3/2) zero), and a Python float's ``**`` raises OverflowError.  Either is one
    sentence naming the values that produced it (and the coefficient that is not finite, if one is).
    """
    given = {n: np.float64(physical[n]) for n in _argnames(fn)}
    try:
        with np.errstate(over="raise", divide="raise", invalid="raise", under="ignore"):
            return {k: float(v) for k, v in zip(keys, fn(**given))}
    except ArithmeticError:          # FloatingPointError, OverflowError, ZeroDivisionError
        pass
    with np.errstate(all="ignore"):
        bad = [k for k, v in zip(keys, fn(**given)) if not math.isfinite(float(v))]
    values = ", ".join(f"{n} = {float(v):g}" for n, v in given.items())
    what = f"give a non-finite {bad[0]}" if bad else f"overflow floating point in the map to {', '.join(keys)}"
    raise InputError(f"{values} {what}: the physical data are out of the range floating point can map")


@lru_cache(maxsize=1)
def _paper() -> tuple:
    d = dimensionless(**conventions.PAPER_PHYSICAL)
    return tuple(sorted(d.items()))


def paper_dimensionless() -> dict:
    """The dimensionless coefficients of the paper's vehicle (``conventions.PAPER_PHYSICAL``, no forcing)."""
    return dict(_paper())


@dataclass(frozen=True)
class Model:
    """The coefficients of Eq. (5), validated.

    Defaults: the paper's λ, α, β (computed from ``conventions.PAPER_PHYSICAL``
    by the generated map), no feedback, no forcing, Ω = 0.8 (Section 4's only
    frequency) and the printed feedback sign +1.

    Attributes
    ----------
    lam, alpha, beta : float
        Cubic stiffness λ = k2/k1, linear damping α, cubic damping β.
    b1, b2 : float
        Delayed displacement and velocity gains.
    tau : float
        Delay (dimensionless, ≥ 0).
    F0, Omega : float
        Forcing amplitude and frequency (Ω > 0).
    feedback_sign : {+1, −1}
        Sign s of U = s·(b1 y(t−τ) + b2 ẏ(t−τ)).
    """

    lam: float | None = None
    alpha: float | None = None
    beta: float | None = None
    b1: float = 0.0
    b2: float = 0.0
    tau: float = 0.0
    F0: float = 0.0
    Omega: float = conventions.SECTION4_OMEGA
    feedback_sign: int = conventions.PRINTED_FEEDBACK_SIGN

    def __post_init__(self):
        for key, row in DECLARED.items():    # each coefficient by its declared domain
            val = getattr(self, key)
            if val is None and row["default"] is None:
                val = paper_dimensionless()[key]
            val = check.held(key, _DOMAIN_CHECK[row["domain"]](key, val))
            if abs(val) > MAX_COEFFICIENT:
                raise InputError(f"{key} = {val:g} is beyond the {MAX_COEFFICIENT:g} a coefficient of "
                                 "the dimensionless Eq. (5) can be (they are O(1) for any vehicle)")
            object.__setattr__(self, key, val)

    # ---------------------------------------------------------------- construction

    @classmethod
    def from_physical(cls, M, k1, k2, C1, C2, A=None, Omega0=None, **rest) -> "Model":
        """The model of a vehicle given in SI units (Eqs. (2), (4), (8)); ``rest``: b1, b2, tau, feedback_sign."""
        d = dimensionless(M, k1, k2, C1, C2, A=A, Omega0=Omega0)
        kw = {k: d[k] for k in TERM_COEFFICIENTS}
        if "F0" in d:
            kw.update(F0=d["F0"], Omega=d["Omega"])
        kw.update(rest)
        return cls(**kw)

    def replace(self, **changes) -> "Model":
        """A copy with some coefficients changed (validated again)."""
        unknown = sorted(set(changes) - set(COEFFICIENTS))
        if unknown:
            raise InputError(f"Model has no coefficient {unknown[0]!r}; its coefficients are {', '.join(COEFFICIENTS)}")
        return dataclasses.replace(self, **changes)

    def unforced(self) -> "Model":
        """The same model with F0 = 0."""
        return self.replace(F0=0.0)

    def as_dict(self) -> dict:
        """All coefficients by name."""
        return {k: getattr(self, k) for k in COEFFICIENTS}

    # ---------------------------------------------------------------- derived quantities

    @property
    def has_saddles(self) -> bool:
        """Whether the unperturbed oscillator has saddles at y1 = ±√(−1/λ) (λ < 0, a softening spring)."""
        return self.lam < 0

    @property
    def saddle_distance(self) -> float:
        """y1 of the saddles of the unperturbed oscillator (generated from Section 4's fixed points).

        Raises
        ------
        InputError
            For λ ≥ 0, where the unperturbed system has a single centre and no saddles.
        """
        if not self.has_saddles:
            raise InputError(f"lam = {self.lam:g} >= 0 (a hardening spring) has no saddles: the unperturbed "
                             "system has a single centre and no heteroclinic cycle")
        return float(_gen_melnikov.saddle_distance(self.lam))

    @property
    def field(self):
        """The generated module of the model's vector field and its Jacobians (``generated.model``)."""
        return _gen_model

    @property
    def declared(self) -> bool:
        """False: the paper's model (Eq. (5)); :class:`DeclaredModel` is a user's."""
        return False

    @property
    def even_terms(self) -> tuple:
        """The coefficients of the terms even in (y, v), which break the field's odd symmetry: none in Eq. (5)."""
        return _even_terms(_declaration.TERMS)

    @property
    def smooth(self) -> bool:
        """Whether every term is a polynomial in (y, v) (no y|y|, v|v|): Eq. (5)'s are."""
        return all(t["smooth"] for t in _declaration.TERMS)

    def symmetric_in(self, parameter: str) -> bool:
        """Whether the model is invariant under y(t) → −y(t + π/Ω) for every value of ``parameter`` (the others
        as they are): its field is odd in the states and stays so as the parameter varies."""
        return parameter not in self.even_terms and all(getattr(self, c) == 0 for c in self.even_terms)

    def rhs_args(self) -> tuple:
        """The parameter tail of ``generated.model.rhs``'s argument list, in its order (read from its signature)."""
        return tuple(float(getattr(self, n)) for n in _argnames(_gen_model.rhs)[5:])


@dataclass(frozen=True)
class ModelSpec:
    """A declared model's tables and its generated field module (``qcar.models`` builds one from a model file).

    Attributes
    ----------
    name : str
        The model's name.
    key : str
        sha256 of the declaration (its tables) and of what derived it: two specs with one key are one model.
    tables : dict
        The declaration's tables (``COEFFICIENTS``, ``TERMS``, ``RESONANCES``, ``MAX_COEFFICIENT``), as in
        ``generated/declaration.py``.
    field : module
        Its generated ``rhs``, ``rhs_jacobian`` and ``rhs_parameter_jacobian``.
    source : str
        Where it came from (the model file), for messages.
    parts : callable or None
        ``parts(name)``: a further generated module of the model, derived on first request (``qcar.models``:
        ``"chart"``, the stability chart's curves, and ``"hopf"``, the Hopf normal form); None if it has none.
    """

    name: str
    key: str
    tables: dict = dataclasses.field(compare=False, hash=False, repr=False)
    field: object = dataclasses.field(compare=False, hash=False, repr=False)
    source: str = dataclasses.field(default="", compare=False)
    parts: object = dataclasses.field(default=None, compare=False, hash=False, repr=False)

    def part(self, name: str):
        """The generated module ``name`` of the model, derived on first request (see ``parts``)."""
        if self.parts is None:
            raise InputError(f"the model {self.name!r} has no generated {name} functions")
        return self.parts(name)

    @property
    def coefficients(self) -> tuple:
        return tuple(row["name"] for row in self.tables["COEFFICIENTS"])


def _declaration_row(name: str) -> dict:
    """The paper's declared coefficient ``name`` (empty if it has none)."""
    return DECLARED.get(name, {})


def declared_values(name: str, rows, limit: float, values: dict) -> dict:
    """Every coefficient of a declared model (its table ``rows``, in order) with its value, validated: ``values``
    given, else the row's default, else the paper's car's for a term of the paper's own; each in its domain and
    at most ``limit`` in magnitude.  What :class:`DeclaredModel` checks, and what ``qcar.models`` checks before a
    model is derived (from the declaration's rows, without its generated modules).

    Raises
    ------
    InputError
        A name that is no coefficient, a value missing, outside its domain or beyond ``limit``.
    """
    rows = {row["name"]: row for row in rows}
    unknown = sorted(set(values) - set(rows))
    if unknown:
        raise InputError(f"the model {name!r} has no coefficient {unknown[0]!r}; its coefficients are "
                         f"{', '.join(rows)}")
    out = {}
    for key, row in rows.items():
        val = values.get(key, row["default"])
        if val is None and row == _declaration_row(key):
            val = paper_dimensionless()[key]                 # a term of the paper's own: the paper's car
        if val is None:
            raise InputError(f"the model {name!r} needs a value of {key} (give it in the model file's "
                             f"[values] or as --coef {key}=VALUE)")
        val = _DOMAIN_CHECK[row["domain"]](key, val)
        if abs(val) > limit:
            raise InputError(f"{key} = {val:g} is beyond the {limit:g} a coefficient of a dimensionless model "
                             "can be")
        out[key] = val
    return out


class DeclaredModel:
    """A user's declared model with its coefficients' values, validated like :class:`Model`.

    Its coefficients are attributes (``m.tau``, ``m.b1``, and the terms' own names); it is immutable, compares
    and hashes by its spec's key and its values, and is what a solver that takes any declared model
    (``qcar.dde.solve``) is given.
    """

    __slots__ = ("spec", "_values")

    def __init__(self, spec: ModelSpec, **values):
        out = declared_values(spec.name, spec.tables["COEFFICIENTS"], spec.tables["MAX_COEFFICIENT"], values)
        object.__setattr__(self, "spec", spec)
        object.__setattr__(self, "_values", tuple(out.items()))

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        for key, val in object.__getattribute__(self, "_values"):
            if key == name:
                return val
        raise AttributeError(f"the model {self.spec.name!r} has no coefficient {name!r}")

    def __setattr__(self, name, value):
        raise AttributeError("a DeclaredModel is immutable: use replace()")

    def __eq__(self, other):
        return isinstance(other, DeclaredModel) and (self.spec, self._values) == (other.spec, other._values)

    def __hash__(self):
        return hash((self.spec.key, self._values))

    def __repr__(self):
        vals = ", ".join(f"{k}={v!r}" for k, v in self._values)
        return f"DeclaredModel({self.spec.name!r}, {vals})"

    @property
    def field(self):
        """The generated module of the declared field and its Jacobians."""
        return self.spec.field

    @property
    def declared(self) -> bool:
        return True

    @property
    def even_terms(self) -> tuple:
        """The coefficients of the terms even in (y, v), which break the field's odd symmetry (a2 of a2·y²)."""
        return _even_terms(self.spec.tables["TERMS"])

    symmetric_in = Model.symmetric_in

    @property
    def smooth(self) -> bool:
        """Whether every term is a polynomial in (y, v) (no y|y|, v|v|)."""
        return all(t["smooth"] for t in self.spec.tables["TERMS"])

    def replace(self, **changes) -> "DeclaredModel":
        """A copy with some coefficients changed (validated again)."""
        return DeclaredModel(self.spec, **{**dict(self._values), **changes})

    def unforced(self) -> "DeclaredModel":
        return self.replace(F0=0.0)

    def as_dict(self) -> dict:
        return dict(self._values)

    def rhs_args(self) -> tuple:
        """The parameter tail of the declared ``rhs``'s argument list, in its order (read from its signature)."""
        values = dict(self._values)
        return tuple(float(values[n]) for n in _argnames(self.spec.field.rhs)[5:])


def _even_terms(terms) -> tuple:
    """The coefficients of the declared terms even in (y, v) (y², yv, v², y^i v^j with i + j even; |y| and |v|
    are even, so y|y| is odd): while they vanish the field is odd, f(−y, −v) = −f(y, v)."""
    return tuple(t["coefficient"] for t in terms if (t["powers"][0] + t["powers"][1]) % 2 == 0)


_FIELDS = tuple(f.name for f in dataclasses.fields(Model))
if _FIELDS != COEFFICIENTS or any((f.default is None) != (DECLARED[f.name]["default"] is None)
                                  or (f.default is not None and f.default != DECLARED[f.name]["default"])
                                  for f in dataclasses.fields(Model)):
    raise RuntimeError(f"qcar.model.Model's fields {_FIELDS} and their defaults are not the declared coefficients "
                       f"{COEFFICIENTS} (generated/declaration.py): update Model")


@lru_cache(maxsize=None)
def _argnames(fn) -> tuple:
    return tuple(inspect.signature(fn).parameters)


@lru_cache(maxsize=None)
def returned_names(fn) -> tuple:
    """The names of what a generated evaluator returns, in order, as its emitted docstring lists them
    (``derive.emit`` writes them under "Returns"), so that no caller retypes them."""
    lines = [ln.strip() for ln in (fn.__doc__ or "").splitlines()]
    try:
        at = lines.index("Returns")
    except ValueError:
        raise TypeError(f"{fn.__name__} is not a generated evaluator (no Returns in its docstring)") from None
    return tuple(n.strip() for n in lines[at + 2].split(","))


def call(fn, model: Model | None = None, /, **values):
    """Call a generated evaluator with every argument bound by name.

    Arguments named like a model coefficient (lam, alpha, beta, b1, b2, tau, F0,
    Omega, feedback_sign) come from ``model`` unless given in ``values``
    (which may be arrays, to vectorise over a coefficient); the others (mu,
    sigma, r, …) must be in ``values``.

    Raises
    ------
    TypeError
        If an argument is missing or ``values`` names one the function does not take
        (a programming error, not bad input).
    """
    names = _argnames(fn)
    extra = set(values) - set(names)
    if extra:
        raise TypeError(f"{fn.__name__} takes no argument {sorted(extra)[0]!r}; it takes {', '.join(names)}")
    own = () if model is None else (model.spec.coefficients if isinstance(model, DeclaredModel) else COEFFICIENTS)
    args = []
    for n in names:
        if n in values:
            args.append(values[n])
        elif n in own:
            args.append(getattr(model, n))
        else:
            raise TypeError(f"{fn.__name__} needs {n!r}")
    return fn(*args)


def as_model(model, name: str = "model", *, declared: bool = False, what: str = "this analysis"):
    """``model`` if it is a :class:`Model` (or, with ``declared``, a :class:`DeclaredModel`), else one sentence.

    A :class:`DeclaredModel` given where only the paper's model is supported is refused by name: ``what``
    (e.g. "qcar.stability.rightmost_roots") does not take a declared model yet.
    """
    if isinstance(model, Model) or (declared and isinstance(model, DeclaredModel)):
        return model
    if isinstance(model, DeclaredModel):
        raise InputError(f"{what} takes the paper's model (Eq. (5)) only, not the declared model "
                         f"{model.spec.name!r}")
    raise InputError(f"{name} must be a qcar.model.Model, got {type(model).__name__}")
