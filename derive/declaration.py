"""The model, declared once: every term, coefficient and resonance that the derivations and qcar use.

A model is a single-degree-of-freedom oscillator with delayed linear feedback and harmonic forcing,

    y'' + y + Σᵢ cᵢ·mᵢ(y, ẏ) = s·(b1 y(t − τ) + b2 ẏ(t − τ)) + F0 sin(Ω t),

in the dimensionless time of Eqs. (3)-(5).  Its declaration (:class:`Declaration`) lists the terms
cᵢ·mᵢ of the left-hand side, each a :class:`Coefficient` times a :class:`Monomial`; the feedback
(b1, b2, τ, s) and the forcing (F0, Ω) are the same for every model.  The paper's model, Eq. (5),
is :data:`PAPER`: λ y³ + α ẏ + β ẏ³.

Monomials are written in a small grammar of their own (:func:`parse_monomial`; nothing is passed to
``eval`` or ``sympify``): factors ``y``, ``v`` (= ẏ), ``|y|``, ``|v|``, each optionally raised to a
whole power with ``^``, joined by ``*``.  A term is a smooth monomial yⁱ ẏʲ with 1 ≤ i + j ≤ 3, or one
of the odd non-smooth terms y|y| and ẏ|ẏ| (a spring or a damper quadratic in its stroke or speed).

Resonances are declared once too (:data:`RESONANCES`): which harmonic of the forcing is near the
linear frequency, whether the forcing is soft (of the order of the damping) or hard, the period of the
response in forcing periods, and whether the unexcited state r = 0 is a steady state.

The emitter writes these tables into ``generated/declaration.py``; qcar reads them from there.
"""

from __future__ import annotations

import keyword
import re
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from derive.checks import require
from derive.symbols import F0, Omega, alpha, b1, b2, beta, lam, mu, sfb, t, tau, y1, y1d, y2, y2d

GENERATED_NAME = "declaration"

MAX_COEFFICIENT = 1e8
"""Largest magnitude of any coefficient of a declared model: the equation is dimensionless, its
coefficients are O(1) for any vehicle, and beyond this their cubes and products overflow the solvers'
arithmetic."""

DOMAINS = ("real", "nonnegative", "positive", "sign")
"""What a coefficient may be: any real number, ≥ 0, > 0, or ±1 (each with magnitude ≤ MAX_COEFFICIENT)."""


class DeclarationError(ValueError):
    """A declaration (a term, a monomial, a coefficient) that is not well formed."""


# ------------------------------------------------------------------------------------------ monomials

_FACTOR = re.compile(r"\s*(?:(\|)\s*([yv])\s*\||([yv]))\s*(?:\^\s*([0-9]+))?\s*")


@dataclass(frozen=True, order=True)
class Monomial:
    """y^i · v^j · |y|^a · |v|^b with v = ẏ, in canonical form.

    Attributes
    ----------
    i, j : int
        Powers of y and v.
    a, b : int
        Powers of |y| and |v| (0 or 1 in a declared term).
    """

    i: int = 0
    j: int = 0
    a: int = 0
    b: int = 0

    @property
    def degree(self) -> int:
        """Total degree (|y| and |v| count one each)."""
        return self.i + self.j + self.a + self.b

    @property
    def smooth(self) -> bool:
        """Whether the monomial is a polynomial in y and v (no |y|, |v|)."""
        return self.a == 0 and self.b == 0

    @property
    def linear(self) -> bool:
        """Whether the monomial is y or v."""
        return self.smooth and self.degree == 1

    def expr(self, y, v) -> sp.Expr:
        """The monomial in the SymPy expressions ``y`` and ``v``."""
        return y**self.i * v**self.j * sp.Abs(y)**self.a * sp.Abs(v)**self.b

    def text(self) -> str:
        """The canonical text in the grammar of :func:`parse_monomial` (``parse_monomial(m.text()) == m``)."""
        parts = []
        for base, power, absolute in (("y", self.i, False), ("v", self.j, False), ("y", self.a, True),
                                      ("v", self.b, True)):
            if power:
                f = f"|{base}|" if absolute else base
                parts.append(f if power == 1 else f"{f}^{power}")
        return "*".join(parts)

    def latex(self) -> str:
        """LaTeX of the monomial, with v written as ẏ."""
        parts = []
        for base, power, absolute in ((r"y", self.i, False), (r"\dot y", self.j, False), (r"y", self.a, True),
                                      (r"\dot y", self.b, True)):
            if power:
                f = rf"|{base}|" if absolute else base
                parts.append(f if power == 1 else f"{{{f}}}^{{{power}}}" if " " in f else f"{f}^{{{power}}}")
        return r" ".join(parts)


def parse_monomial(text: str) -> Monomial:
    """A monomial from its text, e.g. ``"y^3"``, ``"v"``, ``"y*v^2"``, ``"v*|v|"``.

    The grammar: ``factor ('*' factor)*`` with ``factor = ('y' | 'v' | '|y|' | '|v|') ['^' n]`` and ``n``
    a whole number; spaces are ignored.  Repeated factors multiply (``y*y`` is ``y^2``).

    Raises
    ------
    DeclarationError
        If the text is not in the grammar, or is not a term a model may have (see :func:`check_term`).
    """
    if not isinstance(text, str):
        raise DeclarationError(f"a monomial is text such as 'y^3' or 'v*|v|', got {type(text).__name__}")
    if len(text) > 80:
        raise DeclarationError(f"the monomial {text[:40]!r}… is longer than any term a model may have")
    powers = {"y": 0, "v": 0, "|y|": 0, "|v|": 0}
    pos, expect_factor = 0, True
    while True:
        if expect_factor and pos == len(text) and pos > 0:
            raise DeclarationError(f"the monomial {text!r} ends with '*'")
        m = _FACTOR.match(text, pos)
        if not m or m.end() == pos:
            where = text[pos:] or "the end"
            raise DeclarationError(f"the monomial {text!r} is not a product of y, v, |y|, |v| and whole powers "
                                   f"(at {where!r})")
        base = f"|{m.group(2)}|" if m.group(1) else m.group(3)
        n = int(m.group(4)) if m.group(4) is not None else 1
        if n == 0 or n > 3:
            raise DeclarationError(f"the monomial {text!r} raises {base} to {n}: powers are 1, 2 or 3")
        powers[base] += n
        pos, expect_factor = m.end(), False
        if pos == len(text):
            break
        if text[pos] != "*":
            raise DeclarationError(f"the monomial {text!r} is not a product of y, v, |y|, |v| and whole powers "
                                   f"(at {text[pos:]!r})")
        pos, expect_factor = pos + 1, True
    mono = Monomial(powers["y"], powers["v"], powers["|y|"], powers["|v|"])
    check_term(mono, text)
    return mono


def check_term(mono: Monomial, text: str | None = None) -> Monomial:
    """``mono`` if a model may have it as a term: yⁱẏʲ with 1 ≤ i + j ≤ 3, or y|y|, or ẏ|ẏ|."""
    shown = repr(text) if text is not None else mono.text() or "1"
    if mono.smooth:
        if not 1 <= mono.degree <= 3:
            raise DeclarationError(f"the monomial {shown} has degree {mono.degree}: smooth terms y^i v^j have "
                                   "1 <= i + j <= 3")
        return mono
    if mono in (Monomial(i=1, a=1), Monomial(j=1, b=1)):
        return mono
    raise DeclarationError(f"the monomial {shown} is not a term a model may have: the non-smooth terms are "
                           "y*|y| and v*|v|")


# ------------------------------------------------------------------------------------------ coefficients

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,30}\Z")
_FIELD_SYMBOL_NAMES = frozenset(str(v) for v in (y1, y2, y1d, y2d, t, b1, b2, tau, F0, Omega, sfb))
"""The symbols of every model's field besides its terms' coefficients: a coefficient's symbol may not share a name
with one (SymPy would take them for the same symbol)."""
RESERVED = frozenset({"y", "v", "t", "y1", "y2", "y1_delayed", "y2_delayed", "b1", "b2", "tau", "F0", "Omega",
                      "feedback_sign", "omega", "mu", "sigma", "r", "s", "model", "vehicle"})
"""Names a coefficient of a term may not take: the states, time, the feedback and forcing coefficients,
and names the solvers' own arguments use."""


@dataclass(frozen=True)
class Coefficient:
    """One coefficient of a model.

    Attributes
    ----------
    name : str
        Its Python name (an argument of the generated functions, a field of ``qcar.model.Model``).
    symbol : sympy.Symbol
        Its symbol in the derivations.
    latex : str
        LaTeX for figures and tables.
    help : str
        One line for ``--help`` and the docs' parameter tables.
    domain : str
        One of :data:`DOMAINS`.
    default : float or None
        The value a model has when none is given; None: the paper's vehicle's (Section 2's map of
        Table 1's physical data, ``qcar.conventions.PAPER_PHYSICAL``).
    unit : str
        The coefficient's unit with y in metres and time dimensionless ("1" if it has none).
    physical : str
        What it is in the physical data of Eq. (1) (the map of Eqs. (2), (4), (8)), or "" if none.
    option : str
        The command-line option's name (``--<option>``).
    """

    name: str
    symbol: sp.Symbol
    latex: str
    help: str
    domain: str = "real"
    default: float | None = 0.0
    unit: str = "1"
    physical: str = ""
    option: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not _NAME.match(self.name) or keyword.iskeyword(self.name):
            raise DeclarationError(f"a coefficient's name is a letter then letters, digits or '_' (at most 31, not a "
                                   f"Python keyword), got {self.name!r}")
        if self.domain not in DOMAINS:
            raise DeclarationError(f"coefficient {self.name}: domain must be one of {', '.join(DOMAINS)}, "
                                   f"got {self.domain!r}")
        if not self.option:
            object.__setattr__(self, "option", self.name.replace("_", "-"))

    def row(self) -> dict:
        """The coefficient as a table row of plain values (what ``generated/declaration.py`` holds)."""
        return {"name": self.name, "symbol": str(self.symbol), "latex": self.latex, "help": self.help,
                "domain": self.domain, "default": self.default, "unit": self.unit, "physical": self.physical,
                "option": self.option}


@dataclass(frozen=True)
class Term:
    """A term c·m(y, ẏ) of the left-hand side."""

    coefficient: Coefficient
    monomial: Monomial

    def expr(self, y, v) -> sp.Expr:
        return self.coefficient.symbol * self.monomial.expr(y, v)

    def row(self) -> dict:
        m = self.monomial
        return {"coefficient": self.coefficient.name, "monomial": m.text(), "powers": (m.i, m.j, m.a, m.b),
                "smooth": m.smooth, "linear": m.linear, "latex": f"{self.coefficient.latex}\\,{m.latex()}"}


SECTION4_OMEGA = 0.8
"""The forcing frequency of Section 4 (Figs. 5-12), the only one the paper names: the default Ω."""

PRINTED_SIGN = 1.0
"""The sign of U in Eq. (5) as printed, U = +(b1 y(t−τ) + b2 ẏ(t−τ)): the default feedback sign."""

# the feedback and forcing of every model
FEEDBACK = (
    Coefficient("b1", b1, "$b_1$", "delayed displacement gain b1", physical="Kp/k1"),
    Coefficient("b2", b2, "$b_2$", "delayed velocity gain b2", physical="Kd/sqrt(k1 M)"),
    Coefficient("tau", tau, r"$\tau$", "delay τ (dimensionless, >= 0)", domain="nonnegative",
                physical="omega * delay, omega = sqrt(k1/M)"),
)
FORCING = (
    Coefficient("F0", F0, "$F_0$", "forcing amplitude F0", unit="m", physical="A Omega^2 (road amplitude A, m)"),
    Coefficient("Omega", Omega, r"$\Omega$", "forcing frequency Ω (> 0)", domain="positive", default=SECTION4_OMEGA,
                physical="Omega0/omega (road frequency Omega0, rad/s)", option="omega"),
)
SIGN = Coefficient("feedback_sign", sfb, "$s_{fb}$",
                   "sign of U = ±(b1 y(t−τ) + b2 ẏ(t−τ)); +1 as printed in Eq. (5)", domain="sign",
                   default=PRINTED_SIGN)
"""The feedback sign s of U = s·(b1 y(t−τ) + b2 ẏ(t−τ)); its default is Eq. (5) as printed."""


@dataclass(frozen=True)
class Resonance:
    """A resonance of Section 5, declared by its properties (qcar branches on these, not on its name).

    Attributes
    ----------
    name : str
    harmonic : (int, int)
        (p, q): the response's resonant harmonic is (p/q)·Ω, near the linear frequency 1.
    forcing : {"soft", "hard"}
        Soft: F0 = ε f is of the order of the damping (primary resonance); hard: F0 is O(1) and enters
        through the particular amplitude Λ = F0/(2(1 − Ω²)) of the linear response.
    period_multiple : int
        The response's period in forcing periods (q).
    trivial_branch : bool
        Whether r = 0 (no resonant harmonic) is a steady state of the slow flow.
    detuning : str
        How σ is defined.
    """

    name: str
    harmonic: tuple
    forcing: str
    period_multiple: int
    trivial_branch: bool
    detuning: str

    def row(self) -> dict:
        return {"name": self.name, "harmonic": tuple(self.harmonic), "forcing": self.forcing,
                "period_multiple": self.period_multiple, "trivial_branch": self.trivial_branch,
                "detuning": self.detuning}


RESONANCES = (
    Resonance("primary", (1, 1), "soft", 1, False, "Omega = 1 + sigma"),
    Resonance("superharmonic", (3, 1), "hard", 1, False, "3 Omega = 1 + sigma"),
    Resonance("subharmonic", (1, 3), "hard", 3, True, "Omega = 3 + sigma"),
)


# ------------------------------------------------------------------------------------------ models

@dataclass(frozen=True)
class Declaration:
    """A model: its name and the terms of its left-hand side (the feedback and forcing are every model's)."""

    name: str
    terms: tuple

    def __post_init__(self):
        if not self.terms:
            raise DeclarationError(f"the model {self.name!r} has no terms beyond y'' + y")
        names = [term.coefficient.name for term in self.terms]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise DeclarationError(f"the model {self.name!r} names the coefficient {dup[0]} twice")
        monos = [term.monomial for term in self.terms]
        again = sorted({m.text() for m in monos if monos.count(m) > 1})
        if again:
            raise DeclarationError(f"the model {self.name!r} has the monomial {again[0]} twice")
        clash = sorted(set(names) & RESERVED)
        if clash:
            raise DeclarationError(f"the coefficient name {clash[0]!r} is taken (by a state, time, the feedback "
                                   "or the forcing)")

    @property
    def term_coefficients(self) -> tuple:
        return tuple(term.coefficient for term in self.terms)

    @property
    def coefficients(self) -> tuple:
        """Every coefficient, in the order of ``qcar.model.Model``'s fields: the terms', b1, b2, τ, F0, Ω, s."""
        return self.term_coefficients + FEEDBACK + FORCING + (SIGN,)

    @property
    def field_coefficients(self) -> tuple:
        """The coefficients the vector field takes, in its argument order (τ enters through the history)."""
        return tuple(c for c in self.coefficients if c.name != "tau")

    def ordering(self) -> tuple:
        """The order in ε of each small coefficient at primary resonance: ((name, power), …) (:func:`default_ordering`)."""
        return default_ordering(self)

    def restoring(self, y, v) -> sp.Expr:
        """Σ cᵢ·mᵢ(y, v): the declared terms of the left-hand side."""
        return sp.Add(*(term.expr(y, v) for term in self.terms))

    def field(self) -> tuple:
        """(ẏ1, ẏ2) in the plain symbols y1, y2, y1d = y1(t−τ), y2d = y2(t−τ), t of derive.symbols."""
        control = sfb * (b1 * y1d + b2 * y2d)
        return (y2, sp.expand(-y1 - self.restoring(y1, y2) + control + F0 * sp.sin(Omega * t)))

    def tables(self) -> dict:
        """The declaration as plain tables: its name, MAX_COEFFICIENT, COEFFICIENTS, TERMS, RESONANCES."""
        return {"MODEL_NAME": self.name, "MAX_COEFFICIENT": MAX_COEFFICIENT,
                "COEFFICIENTS": tuple(c.row() for c in self.coefficients),
                "TERMS": tuple(term.row() for term in self.terms),
                "RESONANCES": tuple(res.row() for res in RESONANCES)}


PAPER = Declaration(
    name="Naik & Singru (2011), Eq. (5)",
    terms=(
        Term(Coefficient("lam", lam, r"$\lambda$", "cubic stiffness λ = k2/k1 (< 0 softening, > 0 hardening)",
                         default=None, unit="1/m^2", physical="k2/k1"), Monomial(i=3)),
        Term(Coefficient("alpha", alpha, r"$\alpha$", "linear damping α", default=None,
                         physical="C1/sqrt(k1 M)"), Monomial(j=1)),
        Term(Coefficient("beta", beta, r"$\beta$", "cubic damping β", default=None, unit="1/m^2",
                         physical="(C2/M) sqrt(k1/M)"), Monomial(j=3)),
    ),
)
"""The paper's model, Eq. (5): y'' + y + λ y³ + α ẏ + β ẏ³ = s·(b1 y(t−τ) + b2 ẏ(t−τ)) + F0 sin Ωt."""


def default_ordering(model: Declaration) -> tuple:
    """The order in ε of each small coefficient of ``model`` at primary resonance: ((name, power), …).

    The terms' coefficients, then b1, b2 and F0 (τ, Ω and the sign are not small: power 0, not listed).
    With no quadratic term (degree 2) every one is O(ε): the paper's ordering of Section 5, Eqs. (15)-(18),
    which first order uses.  With a quadratic term first order is blind to it (its harmonics are not
    resonant); the ordering that makes it visible puts the quadratic terms at ε and everything else, cubic
    terms, damping, feedback and the forcing, at ε² (Nayfeh & Mook 1979, Sec. 4.2): at second order the
    quadratic term then shifts the backbone as much as the cubic one.
    """
    quadratic = any(tm.monomial.degree == 2 for tm in model.terms)
    out = tuple((tm.coefficient.name, 1 if (not quadratic or tm.monomial.degree == 2) else 2) for tm in model.terms)
    rest = 2 if quadratic else 1
    return out + (("b1", rest), ("b2", rest), ("F0", rest))


ORDER_POWERS = (0, 1, 2)
"""The powers of ε a model file's ``[ordering]`` may give a coefficient (0: not small)."""


def ordering_with(model: Declaration, overrides: dict | None) -> tuple:
    """:func:`default_ordering` of ``model`` with the powers of ``overrides`` ({name: power}) in their place.

    Raises
    ------
    DeclarationError
        A name that is not one of the small coefficients (the terms' coefficients, b1, b2, F0), a power that is
        not 0, 1 or 2, or a power 0: a coefficient that is not small changes the order-ε⁰ problem, which the
        expansion of the primary resonance keeps linear (F0 at ε⁰ is the hard forcing of the superharmonic and
        subharmonic resonances, which their expansion sets itself: ``derive.multiple_scales2.hard_ordering``).
    """
    base = dict(default_ordering(model))
    for name, power in (overrides or {}).items():
        if name not in base:
            raise DeclarationError(f"[ordering] names {name!r}, which is not a small coefficient of the model (its "
                                   f"small coefficients are {', '.join(base)})")
        if isinstance(power, bool) or not isinstance(power, int) or power not in ORDER_POWERS:
            raise DeclarationError(f"[ordering] {name} = {power!r}: the order in epsilon is 0, 1 or 2 (an integer)")
        if power == 0:
            raise DeclarationError(f"[ordering] {name} = 0 makes {name} not small, which the second-order primary "
                                   "resonance does not take (its order-epsilon^0 problem stays y'' + y = 0); give "
                                   "1 or 2")
    return tuple((name, int((overrides or {}).get(name, p))) for name, p in base.items())


MODEL_DOC = "model.md"
"""The document of the declaration, emitted into docs/ beside derivations.md."""


def markdown(model: Declaration = PAPER) -> str:
    """docs/model.md: the declared model, its coefficients and the resonances, as tables."""
    lhs = " + ".join(f"{t.coefficient.name}·{t.monomial.text()}" for t in model.terms)

    def cell(text):                                    # a table cell: its bars escaped
        return str(text).replace("|", "\\|")

    lines = [
        "# The model declaration", "",
        ("<!-- Emitted by derive.emit from derive/declaration.py; `qcar derive --check` fails on any difference. -->"
         if model is PAPER else "<!-- Written by qcar derive --model from a model file. -->"),
        "",
        (f"qcar's model is declared once, in `derive/declaration.py`: **{model.name}**," if model is PAPER else
         f"A declared model (a model file read by `qcar.models`): **{model.name}**,"), "",
        f"    y'' + y + {lhs} = feedback_sign·(b1·y(t − τ) + b2·v(t − τ)) + F0·sin(Ω t),   v = y',", "",
        ("in the dimensionless time t = ω T (ω = √(k1/M)) with y in metres. Every derivation, the numeric model "
         "`qcar.model.Model`, the command-line options, the sweeps and this page read the declaration "
         "(`generated/declaration.py`)." if model is PAPER else
         "in dimensionless time. Its field and the field's Jacobians are derived from this declaration "
         "(`model.py`, beside its tables in `declaration.py`)."), "",
        "## Coefficients", "",
        "| coefficient | option | meaning | may be | default | unit | physical |", "|---|---|---|---|---|---|---|",
    ]
    may = {"real": "any real", "nonnegative": "≥ 0", "positive": "> 0", "sign": "±1"}
    for c in model.coefficients:
        default = (("the paper's car" if model is PAPER or c in PAPER.term_coefficients else "the model file's")
                   if c.default is None else f"{c.default:g}")
        option = f"--{c.option}" if model is PAPER or c not in model.term_coefficients or c in PAPER.term_coefficients \
            else f"--coef {c.name}=VALUE"
        lines.append(f"| `{c.name}` | `{option}` | {cell(c.help)} | {may[c.domain]} | {default} | {c.unit} | "
                     f"{cell(c.physical or '—')} |")
    lines += ["", f"Every coefficient's magnitude is at most {MAX_COEFFICIENT:g}.", "",
              "## Terms", "", "| coefficient | monomial | smooth | linear |", "|---|---|---|---|"]
    for term in model.terms:
        m = term.monomial
        lines.append(f"| `{term.coefficient.name}` | `{cell(m.text())}` | {'yes' if m.smooth else 'no'} | "
                     f"{'yes' if m.linear else 'no'} |")
    lines += ["", "## Resonances (Section 5)", "",
              "| resonance | resonant harmonic | forcing | period (forcing periods) | r = 0 a steady state | detuning |",
              "|---|---|---|---|---|---|"]
    for res in RESONANCES:
        p, q = res.harmonic
        harmonic = ("" if p == 1 else str(p)) + "Ω" + ("" if q == 1 else f"/{q}")
        lines.append(f"| {res.name} | {harmonic} | {res.forcing} | {res.period_multiple} | "
                     f"{'yes' if res.trivial_branch else 'no'} | {res.detuning} |")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------------ a user's model

def user_declaration(name: str, terms: dict) -> Declaration:
    """A user's model from its name and ``{coefficient name: monomial text}`` (a model file's ``[terms]``).

    Each coefficient gets a real symbol of its own name and a help that names its monomial, with no default
    (a model file gives its value); a term of the paper's own (``lam = "y^3"``, ``alpha = "v"``,
    ``beta = "v^3"``) is the paper's coefficient, whose default is the paper's car.  The names of the states,
    time, the feedback and the forcing are refused, so that a user's coefficient can never be read as one.

    Raises
    ------
    DeclarationError
        One sentence on the first thing that is not well formed.
    """
    if not isinstance(name, str) or not name.strip() or len(name) > 200:
        raise DeclarationError("a model's name is a nonempty text of at most 200 characters")
    if not isinstance(terms, dict) or not terms:
        raise DeclarationError(f"the model {name!r} has no terms beyond y'' + y")
    out = []
    paper = {tm.coefficient.name: tm for tm in PAPER.terms}
    for key, text in terms.items():
        if key in RESERVED or key in _FIELD_SYMBOL_NAMES:
            raise DeclarationError(f"the coefficient name {key!r} is taken (by a state, time, the feedback or the "
                                   "forcing)")
        mono = parse_monomial(text)
        if key in paper and paper[key].monomial == mono:      # the paper's own term, as the paper declares it
            out.append(paper[key])
            continue
        latex = f"${key}$" if len(key) == 1 else rf"$\mathrm{{{key}}}$"
        out.append(Term(Coefficient(key, sp.Symbol(key, real=True), latex, f"coefficient of {mono.text()}",
                                    default=None, physical="none (a declared model's own coefficient)"), mono))
    return Declaration(name.strip(), tuple(out))


def checked_jacobian(fld: sp.Matrix, wrt) -> tuple:
    """∂fld/∂wrt row by row, checked against the first-order term of fld's expansion along a symbolic direction
    (a different SymPy operation from ``jacobian``; the direction is real, as |y| and |v| need)."""
    jac = fld.jacobian(wrt)
    e = sp.Symbol("_e", real=True)
    dirs = sp.symbols(f"_d0:{len(wrt)}", real=True)
    moved = fld.subs({w: w + e * dv for w, dv in zip(wrt, dirs)}, simultaneous=True)
    first = sp.diff(moved, e).subs(e, 0)
    require(sp.simplify(first - jac * sp.Matrix(dirs)) == sp.zeros(fld.rows, 1), "J is not the field's derivative")
    return tuple(jac[i, j] for i in range(fld.rows) for j in range(len(wrt)))


def field_functions(model: Declaration) -> list:
    """The numeric evaluators of any declared model: its field and the field's Jacobians.

    The same three functions ``generated/model.py`` has for the paper's model, with the declared
    coefficients as arguments (in the order of ``model.field_coefficients``); each Jacobian is checked
    against the first-order term of the field's expansion along a symbolic direction.
    """
    from derive.emit import FunctionSpec

    fld = sp.Matrix(model.field())
    state_args = ((y1, "y1"), (y2, "y2"), (y1d, "y1_delayed"), (y2d, "y2_delayed"), (t, "t"))
    par_args = tuple((c.symbol, c.name) for c in model.field_coefficients)
    wrt_par = (t,) + tuple(c.symbol for c in model.field_coefficients if c.name != "feedback_sign")
    jacs = [checked_jacobian(fld, wrt) for wrt in ((y1, y2, y1d, y2d), wrt_par)]
    names = ("y1", "y2", "y1_delayed", "y2_delayed")
    pnames = ("t",) + tuple(c.name for c in model.field_coefficients if c.name != "feedback_sign")
    lhs = " + ".join(f"{tm.coefficient.name}*{tm.monomial.text()}" for tm in model.terms)
    eq = f"y'' + y + {lhs} = feedback_sign*(b1*y(t-tau) + b2*v(t-tau)) + F0*sin(Omega*t), v = y'"
    return [
        FunctionSpec(name="rhs", args=state_args + par_args, outputs=tuple(fld),
                     summary=f"Vector field (dy1/dt, dy2/dt) of the declared model {model.name!r}.",
                     equation=eq, returns=("dy1/dt", "dy2/dt")),
        FunctionSpec(name="rhs_jacobian", args=state_args + par_args, outputs=jacs[0],
                     summary="Jacobian of the vector field of rhs with respect to the current and the delayed state.",
                     equation=f"d({eq})/d(y1, y2, y1(t-tau), y2(t-tau)), row by row",
                     returns=tuple(f"d(dy{i}/dt)/d{v}" for i in (1, 2) for v in names)),
        FunctionSpec(name="rhs_parameter_jacobian", args=state_args + par_args, outputs=jacs[1],
                     summary="Derivatives of the vector field of rhs with respect to t and the coefficients.",
                     equation=f"d({eq})/d({', '.join(pnames)}), row by row",
                     returns=tuple(f"d(dy{i}/dt)/d{v}" for i in (1, 2) for v in pnames)),
    ]


def linear_coefficients(model: Declaration) -> tuple:
    """The coefficients of the declared model's linear terms (y and v), in declared order."""
    return tuple(tm.coefficient for tm in model.terms if tm.monomial.linear)


def stability_functions(model: Declaration) -> list:
    """Linear stability of the origin of any declared model, as Section 3 does it for Eq. (5).

    y = 0 is an equilibrium of every declared model (every term vanishes there: each monomial has degree
    >= 1), and only the linear terms survive in the Jacobians at y = 0 (|y|, |v| terms have a zero derivative
    there), so A0 = ∂f/∂y(0), A1 = ∂f/∂y(t−τ)(0) and p(μ) = det(μI − A0 − A1 e^{−μτ}) involve b1, b2, τ, the
    feedback sign and the coefficients of y and v only.  The same five functions (names, arguments) as
    ``generated/stability.py`` emits for the paper's model.
    """
    from derive.emit import FunctionSpec

    f = sp.Matrix(model.field()).subs(F0, 0)
    origin = {y1: 0, y2: 0, y1d: 0, y2d: 0}
    require(sp.simplify(f.subs(origin)) == sp.zeros(2, 1), "y = 0 is not an equilibrium of the unforced model")
    A0 = f.jacobian((y1, y2)).subs(origin)
    A1 = f.jacobian((y1d, y2d)).subs(origin)
    require(not (A0.free_symbols | A1.free_symbols) - {b1, b2, sfb} - {c.symbol for c in linear_coefficients(model)},
            "the linearisation at y = 0 involves more than the linear terms and the feedback")
    E = sp.exp(-mu * tau)
    char = sp.expand((mu * sp.eye(2) - A0 - A1 * E).det())
    lin = tuple((c.symbol, c.name) for c in linear_coefficients(model))
    qp_args = ((mu, "mu"), (b1, "b1"), (b2, "b2"), (tau, "tau")) + lin + ((sfb, "feedback_sign"),)
    lin_args = lin + ((b1, "b1"), (b2, "b2"), (sfb, "feedback_sign"))
    c2, c1, c0 = sp.Poly(char.subs(tau, 0), mu).all_coeffs()
    named = " + ".join(f"{c.name} {tm.monomial.text()}" for c, tm in
                       ((tm.coefficient, tm) for tm in model.terms if tm.monomial.linear)) or "no linear term"
    return [
        FunctionSpec(name="quasi_polynomial", args=qp_args, outputs=(char,),
                     summary="Characteristic quasi-polynomial p(mu) of the linearised delayed feedback (complex).",
                     equation=f"det(mu I - A0 - A1 exp(-mu tau)) of the declared model linearised at y = 0 ({named})",
                     returns=("p",)),
        FunctionSpec(name="quasi_polynomial_dmu", args=qp_args, outputs=(sp.diff(char, mu),),
                     summary="Derivative dp/dmu of the characteristic quasi-polynomial (complex), for Newton's method.",
                     equation="d/dmu of the characteristic quasi-polynomial", returns=("dp/dmu",)),
        FunctionSpec(name="quasi_polynomial_gain_gradient", args=qp_args,
                     outputs=(sp.diff(char, b1), sp.diff(char, b2)),
                     summary="Gradient (dp/db1, dp/db2) of the quasi-polynomial (complex), for root-crossing "
                             "directions.",
                     equation="d/db1 and d/db2 of the characteristic quasi-polynomial", returns=("dp/db1", "dp/db2")),
        FunctionSpec(name="quadratic_coefficients_no_delay", args=lin_args, outputs=(c2, c1, c0),
                     summary="Coefficients (c2, c1, c0) of p(mu) at tau = 0, a quadratic c2 mu^2 + c1 mu + c0.",
                     equation="the characteristic quasi-polynomial at tau = 0", returns=("c2", "c1", "c0")),
        FunctionSpec(name="linearised_matrices", args=lin_args, outputs=tuple(A0) + tuple(A1),
                     summary="Matrices of the linearised DDE y' = A0 y(t) + A1 y(t-tau) at y = 0, row by row.",
                     equation="the Jacobians of the declared field at y = 0, F0 = 0",
                     returns=("A0[0,0]", "A0[0,1]", "A0[1,0]", "A0[1,1]", "A1[0,0]", "A1[0,1]", "A1[1,0]",
                              "A1[1,1]")),
    ]


# ------------------------------------------------------------------------------------------ averaging

_R = sp.Symbol("r", positive=True)
_PSI = sp.Symbol("psi", real=True)
_PHI = sp.Symbol("phi", real=True)
_SIGMA = sp.Symbol("sigma", real=True)


_QUADRANT_SIGNS = ((1, 1), (-1, 1), (-1, -1), (1, -1))


@lru_cache(maxsize=None)
def _quadrant_integral(a: int, b: int, k: int) -> sp.Expr:
    """∫ cos^a ψ sin^b ψ dψ over the k-th quarter period [kπ/2, (k+1)π/2] (SymPy)."""
    return sp.integrate(sp.cos(_PSI) ** a * sp.sin(_PSI) ** b, (_PSI, k * sp.pi / 2, (k + 1) * sp.pi / 2))


def _average(expr) -> sp.Expr:
    """(1/2π) ∫₀^{2π} expr dψ, with |cos ψ| and |sin ψ| resolved quadrant by quadrant (on each quarter period
    their signs are fixed: |cos ψ| = ±cos ψ, |sin ψ| = ±sin ψ), so that every term is a coefficient times
    cos^a ψ sin^b ψ, integrated by SymPy once per (a, b, quadrant)."""
    expr = sp.expand(sp.expand_trig(expr))
    c, sn = sp.cos(_PSI), sp.sin(_PSI)
    total = 0
    for k, (cs, ss) in enumerate(_QUADRANT_SIGNS):
        piece = sp.expand(expr.replace(sp.Abs, lambda a: a.subs({c: cs * c, sn: ss * sn}, simultaneous=True)))
        require(not piece.has(sp.Abs), "an absolute value is not of cos(psi) or sin(psi)")
        for term in sp.Add.make_args(piece):
            powers = term.as_powers_dict()
            a, b = int(powers.get(c, 0)), int(powers.get(sn, 0))
            coeff = term / (c**a * sn**b)
            require(not coeff.has(_PSI), "a term is not a coefficient times cos^a sin^b of the fast phase")
            total += coeff * _quadrant_integral(a, b, k)
    return sp.expand(total / (2 * sp.pi))


def averaged_primary(model: Declaration) -> dict:
    """First-order averaging of the declared model at primary resonance, Ω = 1 + σ (soft forcing).

    With y = r cos ψ, ẏ = −r sin ψ, ψ = Ω t + φ (the van der Pol transformation; at first order the delayed
    state is y(t − τ) = r cos(ψ − τ)), the declared terms and the feedback, h = Σ c·m(y, ẏ) −
    s (b1 y(t−τ) + b2 ẏ(t−τ)), average to S(r) = ⟨h sin ψ⟩ and C(r) = ⟨h cos ψ⟩, and the slow flow is
    r' = S − (F0/2) cos φ, r φ' = C − σ r + (F0/2) sin φ.  Its steady states solve the polynomial
    G(r) = (σ r − C)² + S² − F0²/4 (φ eliminated).  Non-smooth terms average like any other: ẏ|ẏ| gives
    S = −(4/(3π)) c r², the equivalent viscous damping (8/(3π)) c r.

    Returns
    -------
    dict
        ``S``, ``C`` (polynomials in r), ``flow`` (r', φ'), ``jacobian`` of the flow in (r, φ), ``phase``
        (cos φ, sin φ at a steady state) and ``G`` (its coefficients in r, highest power first).
    """
    y, v = _R * sp.cos(_PSI), -_R * sp.sin(_PSI)
    h = model.restoring(y, v) - sfb * (b1 * _R * sp.cos(_PSI - tau) - b2 * _R * sp.sin(_PSI - tau))
    # |r cos ψ| = r |cos ψ| (r > 0): the quadrant rule then sees only |cos ψ| and |sin ψ|
    h = h.replace(sp.Abs, lambda a: _R * sp.Abs(sp.simplify(a / _R)))
    S = sp.expand(_average(h * sp.sin(_PSI)))
    C = sp.expand(_average(h * sp.cos(_PSI)))
    for part in (S, C):
        require(not part.has(_PSI), "the averages still depend on the fast phase")
        require(sp.Poly(part, _R).degree() <= 3, "an average is not a polynomial in r of degree <= 3")
    rdot = S - F0 / 2 * sp.cos(_PHI)
    phidot = (C - _SIGMA * _R + F0 / 2 * sp.sin(_PHI)) / _R
    cos_phi, sin_phi = 2 * S / F0, 2 * (_SIGMA * _R - C) / F0
    steady = {sp.cos(_PHI): cos_phi, sp.sin(_PHI): sin_phi}
    require(sp.simplify(rdot.subs(steady)) == 0 and sp.simplify(phidot.subs(steady)) == 0,
            "the phase of a steady state does not make the slow flow vanish")
    G = sp.expand((_SIGMA * _R - C) ** 2 + S**2 - F0**2 / 4)
    require(sp.simplify(G - F0**2 / 4 * (cos_phi**2 + sin_phi**2 - 1)) == 0, "G is not cos² + sin² = 1")
    flow = sp.Matrix([rdot, phidot])
    return {"S": S, "C": C, "flow": tuple(flow), "jacobian": tuple(flow.jacobian([_R, _PHI])),
            "phase": (cos_phi, sin_phi), "G": tuple(sp.Poly(G, _R).all_coeffs())}


def averaging_functions(model: Declaration) -> list:
    """The primary resonance of a declared model by first-order averaging (:func:`averaged_primary`)."""
    from derive.emit import FunctionSpec

    a = averaged_primary(model)
    coefs = tuple((c.symbol, c.name) for c in model.term_coefficients)
    tail = coefs + ((b1, "b1"), (b2, "b2"), (tau, "tau"), (sfb, "feedback_sign"))
    eq = "first-order averaging at Omega = 1 + sigma: r' = S(r) - (F0/2) cos(phi), r phi' = C(r) - sigma r + " \
         "(F0/2) sin(phi)"
    deg = len(a["G"]) - 1
    return [
        FunctionSpec(name="primary_response_polynomial", args=((_SIGMA, "sigma"), (F0, "F0")) + tail,
                     outputs=a["G"],
                     summary="Coefficients of G(r) = (sigma r - C)^2 + S^2 - F0^2/4, whose positive roots are the "
                             "steady amplitudes.", equation=eq + "; G is the steady state with phi eliminated",
                     returns=tuple(f"g{deg - k}" for k in range(deg + 1))),
        FunctionSpec(name="primary_phase", args=((_R, "r"), (_SIGMA, "sigma"), (F0, "F0")) + tail,
                     outputs=a["phase"], summary="cos(phi), sin(phi) of the steady state of amplitude r.",
                     equation=eq, returns=("cos_phi", "sin_phi")),
        FunctionSpec(name="primary_slow_flow_jacobian", args=((_R, "r"), (_PHI, "phi"), (_SIGMA, "sigma"),
                                                              (F0, "F0")) + tail,
                     outputs=a["jacobian"], summary="Jacobian of the slow flow (r', phi') in (r, phi), row by row.",
                     equation=eq, returns=("dr'/dr", "dr'/dphi", "dphi'/dr", "dphi'/dphi")),
        FunctionSpec(name="primary_averages", args=((_R, "r"),) + tail, outputs=(a["S"], a["C"]),
                     summary="The averages S(r) = <h sin psi>, C(r) = <h cos psi> of the declared terms and the "
                             "feedback.", equation=eq, returns=("S", "C")),
    ]


# ------------------------------------------------------------------------------------------ hard forcing

_THETA = sp.Symbol("theta", real=True)
_GAMMA = sp.Symbol("gamma", real=True)

HARD_NOT_SMOOTH = ("the superharmonic and subharmonic resonances are derived for smooth terms only: with a "
                   "non-smooth term (y*|y|, v*|v|) the average over the two-frequency motion has every harmonic of "
                   "the slow phase, so its steady states are not the roots of one polynomial in r")
"""Why a declared model with a non-smooth term has no hard-forced resonance (the API and the CLI say it)."""


def hard_forced_amplitude() -> sp.Expr:
    """X of the non-resonant forced response X sin(Ω t) of y'' + y = F0 sin(Ω t): X = F0/(1 − Ω²) (= 2Λ)."""
    X = sp.Symbol("X")
    yf = X * sp.sin(Omega * t)
    rest = sp.expand(sp.diff(yf, t, 2) + yf - F0 * sp.sin(Omega * t))
    (sol,) = sp.solve(sp.expand(rest / sp.sin(Omega * t)), X)
    require(sp.simplify((sp.diff(yf, t, 2) + yf - F0 * sp.sin(Omega * t)).subs(X, sol)) == 0,
            "X sin(Omega t) does not solve y'' + y = F0 sin(Omega t)")
    return sp.factor(sol)


def _resonance_relation(res: Resonance) -> sp.Expr:
    """σ of ``res`` from its harmonic (p, q): p Ω = q + σ, checked against its declared detuning text."""
    p, q = res.harmonic
    stated = ("" if p == 1 else f"{p} ") + f"Omega = {q} + sigma"
    require(res.detuning == stated,
            f"the detuning {res.detuning!r} of {res.name} is not p Omega = q + sigma for its harmonic {res.harmonic}")
    return p * Omega - q


def _vanishes(expr) -> bool:
    """Whether ``expr``, a rational function of r, Ω and cos/sin of θ, τ, Ωτ, is zero (sin² + cos² = 1 used)."""
    e = sp.expand(sp.numer(sp.together(sp.expand(expr))))
    for ang in (_THETA, tau, Omega * tau):
        e = sp.expand(e.subs(sp.sin(ang) ** 2, 1 - sp.cos(ang) ** 2))
    return e == 0


def averaged_hard(model: Declaration, res: Resonance) -> dict:
    """First-order averaging of a declared model (smooth terms) at a hard-forced resonance ``res``.

    With hard forcing the response is y = r cos ψ + X sin(Ω t), X = F0/(1 − Ω²) the non-resonant forced part
    (:func:`hard_forced_amplitude`), and the resonant harmonic (p/q)Ω (``res.harmonic`` = (p, q)) near 1:
    ψ = (p/q)Ω t − γ with p Ω = q + σ.  Writing φ = Ω t/q, ψ = p φ − γ and Ω t = q φ, so the motion is
    2π-periodic in φ at fixed (r, γ).  Variation of constants for the resonant part (y'' + y = −H with
    H = Σ c·m(y, ẏ) − s (b1 y(t−τ) + b2 ẏ(t−τ)); at first order the delayed resonant part is r cos(ψ − τ) and
    the delayed forced part X sin(Ω(t − τ))) gives, averaged over φ,

        r' = ⟨H sin ψ⟩,      r γ' = r σ/q − ⟨H cos ψ⟩.

    Each harmonic is written in exponentials of φ and the average is the φ⁰ coefficient (product to sum); for
    terms of degree <= 3 the only slow phase left is θ = q γ (checked), once:
    ⟨H sin ψ⟩ = S0 + S1 cos θ + S2 sin θ, ⟨H cos ψ⟩ = C0 + C1 cos θ + C2 sin θ, and the slow flow in (r, θ)
    is r' = ⟨H sin ψ⟩, θ' = σ − q ⟨H cos ψ⟩/r (θ is Section 5's θ = σT1 − nΦ, n = q, for Eq. (5)).  The
    θ-harmonic matrix M = [[S1, S2], [C1, C2]] is conformal (M Mᵀ = k I, checked), so a steady state has
    G(r) = S0² + (r σ/q − C0)² − k = 0 (θ eliminated), divided by r² when r = 0 is a steady state
    (``res.trivial_branch``, checked: then G has the factor r²).

    Returns
    -------
    dict
        ``flow`` (r', θ'), ``jacobian`` (in (r, θ), row by row), ``phase`` (cos θ, sin θ at a steady state),
        ``G`` (coefficients in r, highest first), ``averages`` (S0, S1, S2, C0, C1, C2), ``trivial_rate``
        (dr'/dr at r = 0 without the θ harmonics, when ``res.trivial_branch``) and ``X``.

    Raises
    ------
    DeclarationError
        If the model has a non-smooth term (:data:`HARD_NOT_SMOOTH`), or no term excites the resonance at first
        order (k = 0: e.g. a linear model, or y² alone, whose harmonics are 2Ω and 0, at a 3:1 resonance).
    """
    require(res.forcing == "hard", f"{res.name} is not a hard-forced resonance")
    if not all(tm.monomial.smooth for tm in model.terms):
        raise DeclarationError(HARD_NOT_SMOOTH)
    p, q = res.harmonic
    require(q == res.period_multiple, f"{res.name}: the period multiple is not q of its harmonic")
    sig = _resonance_relation(res)
    X = hard_forced_amplitude()
    E, P, W, G_, Dt, Dw = sp.symbols("_E _P _W _G _Dt _Dw")   # e^{jφ}, e^{jψ}, e^{jΩt}, e^{jγ}, e^{jτ}, e^{jΩτ}

    def cos_(z):
        return (z + 1 / z) / 2

    def sin_(z):
        return (z - 1 / z) / (2 * sp.I)

    Xs = sp.Symbol("_X", real=True)            # X, kept a symbol while averaging (a polynomial in it)
    y = _R * cos_(P) + Xs * sin_(W)
    v = -_R * sin_(P) + Xs * Omega * cos_(W)
    yd = _R * cos_(P / Dt) + Xs * sin_(W / Dw)
    vd = -_R * sin_(P / Dt) + Xs * Omega * cos_(W / Dw)
    H = model.restoring(y, v) - sfb * (b1 * yd + b2 * vd)

    def average(expr):
        lau = sp.expand(expr.subs({P: E**p / G_, W: E**q}, simultaneous=True))
        const = 0
        for term in sp.Add.make_args(lau):
            c, k = term.as_coeff_exponent(E)
            require(not c.has(E), "a term is not a power of exp(j phi) times a coefficient")
            if k == 0:
                const += c
        const = sp.expand(const)
        for term in sp.Add.make_args(const):
            k = term.as_coeff_exponent(G_)[1]
            require(k in (0, q, -q), f"the slow phase enters {res.name}'s average as e^({k} j gamma), not as theta "
                                     "= q gamma once")
        # e^{jkγ} = e^{j(k/q)θ}, k = 0, ±q; then e^{±jθ}, e^{±jτ}, e^{±jΩτ} (each to the power ±1) as cos ± j sin
        T = sp.Symbol("_T")
        z = sp.Add(*(c * T ** (k // q) for c, k in (tm.as_coeff_exponent(G_) for tm in sp.Add.make_args(const))))
        angle = {T: _THETA, Dt: tau, Dw: Omega * tau}
        for sym in angle:
            require(all(abs(tm.as_coeff_exponent(sym)[1]) <= 1 for tm in sp.Add.make_args(sp.expand(z))),
                    "a phase factor enters to a power beyond one")
        cis = {s_ ** e: sp.cos(a_) + e * sp.I * sp.sin(a_) for s_, a_ in angle.items() for e in (1, -1)}
        z = sp.expand(sp.expand(z).xreplace(cis))
        require(not z.has(T, Dt, Dw), "a phase factor is left after cos + j sin")
        z = sp.expand(z.subs({sp.sin(_THETA)**2: 1 - sp.cos(_THETA)**2}))
        imag = sp.expand(z.coeff(sp.I))
        require(_vanishes(imag), "an average is not real")
        return sp.expand(z - imag * sp.I)

    S = average(H * sin_(P))
    C = average(H * cos_(P))
    ct, st = sp.cos(_THETA), sp.sin(_THETA)
    parts = []
    for A in (S, C):
        A1, A2 = A.coeff(ct), A.coeff(st)
        A0 = sp.expand(A - A1 * ct - A2 * st)
        require(not (A0.has(_THETA) or A1.has(_THETA) or A2.has(_THETA)), "an average is not a0 + a1 cos + a2 sin")
        parts.append((A0, sp.expand(A1), sp.expand(A2)))
    (S0, S1, S2), (C0, C1, C2) = parts
    k = sp.expand(S1**2 + S2**2)
    if k == 0:          # no term of the model excites this harmonic at first order (e.g. only linear terms)
        raise DeclarationError(f"the {res.name} resonance is not excited at first order by the declared terms "
                               "(their average has no forcing of the resonant harmonic)")
    require(_vanishes(S1 * C1 + S2 * C2) and _vanishes(C1**2 + C2**2 - k),
            "the theta harmonics are not conformal (M M^T = k I)")
    rdot = sp.expand(S0 + S1 * ct + S2 * st)
    thdot = _SIGMA - q * (C0 + C1 * ct + C2 * st) / _R
    b = sp.Matrix([-S0, _R * _SIGMA / q - C0])
    M = sp.Matrix([[S1, S2], [C1, C2]])
    nx, ny = M.T * b                                   # k (cos θ, sin θ) at a steady state
    require(_vanishes(k * S0 + S1 * nx + S2 * ny) and _vanishes(k * (C0 - _R * _SIGMA / q) + C1 * nx + C2 * ny),
            "the phase of a steady state does not make the slow flow vanish")
    Gr = sp.expand(S0**2 + (_R * _SIGMA / q - C0) ** 2 - k)
    require(_vanishes(k * Gr - (nx**2 + ny**2 - k**2)), "G is not cos² + sin² = 1")
    cos_th, sin_th = nx / k, ny / k
    trivial_rate = None
    if res.trivial_branch:
        require(sp.expand(Gr.subs(_R, 0)) == 0 and sp.expand(sp.diff(Gr, _R).subs(_R, 0)) == 0,
                f"r = 0 is declared a steady state of {res.name} but G has no factor r^2")
        require(sp.expand(rdot.subs(_R, 0)) == 0, f"r = 0 is declared a steady state of {res.name} but r' != 0 there")
        Gr = sp.expand(sp.cancel(Gr / _R**2))
        trivial_rate = sp.expand(sp.diff(S0, _R).subs(_R, 0))
    else:
        require(sp.expand(Gr.subs(_R, 0)) != 0, f"r = 0 is a steady state of {res.name}, declared not to be")
    flow = sp.Matrix([rdot, thdot])
    jac = flow.jacobian([_R, _THETA])
    # sfb² = 1 and sin² τ + cos² τ = 1 keep the emitted polynomial short (identities only)
    tidy = lambda e: sp.expand(sp.expand(e).subs(sfb**2, 1).subs(sp.sin(tau)**2, 1 - sp.cos(tau)**2))  # noqa: E731
    at_x = lambda e: None if e is None else sp.sympify(e).subs(Xs, X)  # noqa: E731
    return {"flow": tuple(at_x(e) for e in flow), "jacobian": tuple(at_x(e) for e in jac),
            "phase": (at_x(cos_th), at_x(sin_th)),
            "G": tuple(tidy(at_x(c)) for c in sp.Poly(Gr, _R).all_coeffs()),
            "averages": tuple(at_x(e) for e in (S0, S1, S2, C0, C1, C2)), "trivial_rate": at_x(trivial_rate),
            "X": X, "sigma": sig}


def hard_resonance_functions(model: Declaration) -> list:
    """The hard-forced resonances of a declared model by first-order averaging (:func:`averaged_hard`).

    For each resonance of :data:`RESONANCES` with hard forcing: the steady-state polynomial G(r) (θ eliminated;
    divided by r² where r = 0 is a steady state), the phase of a steady state, the slow flow and its Jacobian in
    (r, θ), the growth rate of r = 0 where it is a steady state, and (where it is not) the cusp system
    G = G_r = G_rr = 0 with its derivatives, for the critical force.  A model with a non-smooth term has none
    (:data:`HARD_NOT_SMOOTH`), nor has a resonance that no term excites at first order.  Ω is an argument of its own, as in ``generated/resonance.py``.
    """
    from derive.emit import FunctionSpec

    if not all(tm.monomial.smooth for tm in model.terms):
        return []
    coefs = tuple((c.symbol, c.name) for c in model.term_coefficients)
    tail = ((_SIGMA, "sigma"), (Omega, "Omega"), (F0, "F0")) + coefs + ((b1, "b1"), (b2, "b2"), (tau, "tau"),
                                                                         (sfb, "feedback_sign"))
    specs = []
    for res in RESONANCES:
        if res.forcing != "hard":
            continue
        try:
            a = averaged_hard(model, res)
        except DeclarationError:        # not excited at first order: the resonance has no functions, qcar says why
            continue
        p, q = res.harmonic
        name = res.name
        eq = (f"first-order averaging at {res.detuning} (hard forcing): y = r cos(psi) + F0/(1 - Omega^2) sin(Omega t), "
              f"psi = ({p}/{q}) Omega t - theta/{q}; r' = <H sin psi>, theta' = sigma - {q} <H cos psi>/r")
        deg = len(a["G"]) - 1
        rt = ((_R, "r"), (_THETA, "theta"))
        specs += [
            FunctionSpec(name=f"{name}_response_polynomial", args=tail, outputs=a["G"],
                         summary=f"Coefficients in r, highest first, of the {name} steady-state function G(r) "
                                 "(theta eliminated" + ("; divided by r^2, r = 0 being a steady state)."
                                                        if res.trivial_branch else ")."),
                         equation=eq, returns=tuple(f"g{deg - i}" for i in range(deg + 1))),
            FunctionSpec(name=f"{name}_phase", args=((_R, "r"),) + tail, outputs=a["phase"],
                         summary=f"cos(theta), sin(theta) of the {name} steady state of amplitude r.", equation=eq,
                         returns=("cos_theta", "sin_theta")),
            FunctionSpec(name=f"{name}_slow_flow", args=rt + tail, outputs=a["flow"],
                         summary=f"The {name} slow flow (r', theta').", equation=eq, returns=("dr/dt", "dtheta/dt")),
            FunctionSpec(name=f"{name}_slow_flow_jacobian", args=rt + tail, outputs=a["jacobian"],
                         summary=f"Jacobian of the {name} slow flow in (r, theta), row by row.", equation=eq,
                         returns=("dr'/dr", "dr'/dtheta", "dtheta'/dr", "dtheta'/dtheta")),
        ]
        if res.trivial_branch:
            specs.append(FunctionSpec(name=f"{name}_trivial_rate", args=tail, outputs=(a["trivial_rate"],),
                                      summary=f"Growth rate of r = 0 of the {name} slow flow without its theta "
                                              "harmonics (stable iff < 0), as Section 5 classifies it.",
                                      equation=eq, returns=("rate",)))
        else:
            specs.append(_cusp_spec(name, a["G"], tail, eq))
    return specs


def _cusp_spec(name: str, coeffs, tail, eq):
    """The cusp system G = G_r = G_rr = 0 of a steady-state polynomial G(r) (``coeffs``, highest first) and its
    partial derivatives in (r, σ, Ω, F0), for Newton's method on the critical force."""
    from derive.emit import FunctionSpec

    deg = len(coeffs) - 1
    G = sp.Add(*(c * _R ** (deg - i) for i, c in enumerate(coeffs)))
    system = [G, sp.diff(G, _R), sp.diff(G, _R, 2)]
    jac = [sp.expand(sp.diff(e, v)) for e in system for v in (_R, _SIGMA, Omega, F0)]
    return FunctionSpec(
        name=f"{name}_cusp_system", args=((_R, "r"),) + tail, outputs=tuple(system) + tuple(jac),
        summary=f"The cusp system (G, dG/dr, d2G/dr2) of the {name} steady-state function and its partial "
                "derivatives in (r, sigma, Omega, F0), row by row: its root with r > 0 is the critical force.",
        equation=eq + "; the cusp G = G_r = G_rr = 0",
        returns=("G", "G_r", "G_rr") + tuple(f"d{g}/d{v}" for g in ("G", "G_r", "G_rr")
                                             for v in ("r", "sigma", "Omega", "F0")))


def primary_cusp_functions(model: Declaration) -> list:
    """The cusp system of the declared model's primary resonance (:func:`averaged_primary`'s G(r)), for its critical
    force; Ω is an argument (G does not depend on it: soft forcing) so that every resonance's system is alike."""
    a = averaged_primary(model)
    coefs = tuple((c.symbol, c.name) for c in model.term_coefficients)
    tail = ((_SIGMA, "sigma"), (Omega, "Omega"), (F0, "F0")) + coefs + ((b1, "b1"), (b2, "b2"), (tau, "tau"),
                                                                         (sfb, "feedback_sign"))
    return [_cusp_spec("primary", a["G"], tail, "first-order averaging at Omega = 1 + sigma (soft forcing)")]
