"""qcar.conventions: each convention defined once, and the figure sign's reason checked, not assumed."""

import io
import re
import tokenize
from pathlib import Path

import numpy as np

from qcar import conventions, resonance
from qcar.model import Model
from qcar.stability import rightmost_roots

QCAR = Path(__file__).resolve().parents[2] / "qcar"


def _code(text: str) -> str:
    """The source without its strings and comments (the prose may name formulas; the code may not retype them)."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type not in (tokenize.STRING, tokenize.COMMENT):
            out.append(tok.string)
    return " ".join(out)


def _sources():
    return {p: _code(p.read_text(encoding="utf-8")) for p in QCAR.rglob("*.py") if p.name != "conventions.py"}


def test_the_signs_are_defined_in_one_place():
    for path, text in _sources().items():
        assert not re.search(r"\b\w*SIGN\w*\s*=\s*[-+]?\s*1\b", text), path
        # a solver's or command's default sign is the convention, never a literal
        assert not re.search(r"feedback_sign\s*(:\s*int\s*)?=\s*[-+]?\s*1\b", text), path


def test_derived_constants_are_not_typed_by_hand():
    """The saddle distance and the hard-forcing amplitude come from generated/, not from retyped formulas."""
    for path, text in _sources().items():
        code = text.replace(" ", "")
        assert "sqrt(-1" not in code and "sqrt(-1.0" not in code, path
        assert "/(1.0-float(Om" not in code and "/(1-Omega**2" not in code, path


def test_the_figures_need_the_other_sign_as_the_reason_says():
    """Under the printed sign the gains of Figs. 8-11 destabilise the origin at the figures' delays and make
    a_e > 0; under the figure sign the origin is stable and a_e < 0."""
    b1, b2 = conventions.FIGURE_GAINS
    for tau in (0.1, 0.4):
        printed = Model(b1=b1, b2=b2, tau=tau, feedback_sign=conventions.PRINTED_FEEDBACK_SIGN)
        figure = printed.replace(feedback_sign=conventions.FIGURE_FEEDBACK_SIGN)
        assert rightmost_roots(printed, count=2).spectral_abscissa > 0
        assert rightmost_roots(figure, count=2).spectral_abscissa < 0
        a_printed = resonance.effective("primary", [0.0], printed)["a_e"][0]
        a_figure = resonance.effective("primary", [0.0], figure)["a_e"][0]
        assert a_printed > 0 > a_figure


def test_defaults_are_consistent():
    w = conventions.DEFAULT_WINDOW
    assert w[0] < w[1] and w[2] < w[3]
    assert conventions.ESCAPE_FACTOR > 1 and conventions.DEFAULT_PERIODS > 0 and conventions.DEFAULT_STEP > 0
    assert conventions.RESONANCES == ("primary", "superharmonic", "subharmonic")
    # the window holds the saddles of the paper's car, and the escape radius lies beyond them
    a = Model().saddle_distance
    assert w[0] < -a < a < w[1] and conventions.ESCAPE_FACTOR * a > a
    assert np.isfinite(conventions.STATED_FORCING)
