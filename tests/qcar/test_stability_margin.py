"""The delay margin (qcar.stability.margin) against the spectral roots on either side of each switch and against
the D-subdivision curve of Eq. (12) at the margin."""

import math

import numpy as np
import pytest

from generated import stability as gen
from qcar.errors import InputError
from qcar.model import Model, call
from qcar.stability import rightmost_roots
from qcar.stability.margin import delay_margin


def _abscissa(model, tau):
    return rightmost_roots(model.replace(tau=tau), count=2).spectral_abscissa


@pytest.mark.parametrize("kw", [dict(b1=0.3, b2=0.8, feedback_sign=-1),       # the paper's figure gains
                                dict(b1=-0.2, b2=-0.3, feedback_sign=1)])
def test_the_margin_is_where_the_spectral_roots_cross_and_on_the_hopf_curve(kw):
    m = Model(lam=0.1, alpha=0.1, beta=0.0, **kw)
    res = delay_margin(m)
    assert res.stable_at_zero and res.margin is not None and res.margin > 0
    assert _abscissa(m, res.margin * (1 - 1e-4)) < 0 < _abscissa(m, res.margin * (1 + 1e-4))
    first = res.crossings[0]
    assert first.tau == res.margin and first.direction == 1
    # the gains are on Eq. (12)'s Hopf curve at that delay and frequency (the D-subdivision, independent)
    b1, b2 = call(gen.hopf_curve, m.replace(tau=res.margin), s=first.omega)
    assert (float(b1), float(b2)) == pytest.approx((m.b1, m.b2), abs=1e-9)


def test_stability_switches_are_the_spectral_roots_sign_changes():
    # p = μ² + 0.1μ + 1 + 0.3 e^{−μτ}: two crossing frequencies, one destabilising and one stabilising,
    # so stability is lost and regained before it is lost for good
    m = Model(lam=0.0, alpha=0.1, beta=0.0, b1=-0.3, b2=0.0, feedback_sign=1)
    res = delay_margin(m, tau_max=40.0)
    assert res.switches >= 3 and len(res.windows) >= 2
    for lo, hi in res.windows:
        mid = 0.5 * (lo + hi)
        assert _abscissa(m, mid) < 0, (lo, hi)
        if 0 < hi < res.tau_max:
            assert _abscissa(m, hi * (1 + 1e-4)) > 0
        if lo > 0:
            assert _abscissa(m, lo * (1 - 1e-4)) > 0
    gaps = [(a[1], b[0]) for a, b in zip(res.windows, res.windows[1:])]
    assert all(_abscissa(m, 0.5 * (a + b)) > 0 for a, b in gaps)


def test_without_feedback_no_delay_can_destabilise_and_unstable_stays_unstable():
    assert delay_margin(Model(lam=0.1, alpha=0.1, beta=0.0)).margin is None
    unstable = delay_margin(Model(lam=0.1, alpha=-0.05, beta=0.0, b1=0.01))
    assert unstable.margin == 0.0 and not unstable.stable_at_zero
    with pytest.raises(InputError):
        delay_margin(Model(lam=0.1, alpha=0.1, beta=0.0, b1=0.1), tau_max=-1.0)


def test_a_declared_model_has_the_margin_of_its_linearisation():
    from pathlib import Path

    from qcar import models

    shipped = Path(__file__).resolve().parents[2] / "examples" / "models"
    qd = models.load(shipped / "quadratic-damper.toml", b1=0.3, b2=0.8, feedback_sign=-1)
    paper = Model(lam=-1.0, alpha=qd.alpha, beta=0.3, b1=0.3, b2=0.8, feedback_sign=-1)
    assert delay_margin(qd).margin == pytest.approx(delay_margin(paper).margin, rel=1e-12)


def test_a_cars_delay_margin_in_ms_is_where_its_roots_cross(qcar_main):
    # the softening example car: its gains from the file, the margin in ms from the command, and the car's
    # rightmost root on either side of that delay (the delay converted back by the car's own time scale)
    import json
    from pathlib import Path

    from qcar import vehicle

    path = Path(__file__).resolve().parents[2] / "examples" / "vehicles" / "softening.toml"
    car = vehicle.load(path)
    r = qcar_main("stability", "margin", "--vehicle", str(path), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    ms = out["margin_ms"]
    assert ms == pytest.approx(1000 * out["margin"] / car.dimensionless()["omega"])
    m = car.model()
    for factor, sign in ((1 - 1e-4, -1), (1 + 1e-4, 1)):
        tau = factor * ms / 1000 * car.dimensionless()["omega"]
        assert np.sign(_abscissa(m, tau)) == sign
