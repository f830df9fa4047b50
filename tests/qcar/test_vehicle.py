"""qcar.vehicle: the vehicle file, its refusals, and the physical map checked against physics in SI units."""

import math

import numpy as np
import pytest

from qcar import vehicle
from qcar.errors import InputError
from qcar.stability import rightmost_roots

FILE = """
[vehicle]
M = 400.0
k1 = 25000.0
k2 = 5.0e5
C1 = 1500.0
C2 = 100.0
[road]
A = 0.02
f0 = 1.5
[control]
Kp = 5000.0
Kd = 600.0
delay = 0.03
sign = -1
"""


def _write(tmp_path, text, name="car.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_issue_example_loads_and_maps(tmp_path):
    v = vehicle.load(_write(tmp_path, FILE))
    d = v.dimensionless()
    w = math.sqrt(25000.0 / 400.0)
    assert d["omega"] == pytest.approx(w, rel=1e-15)
    assert d["b1"] == pytest.approx(5000.0 / 25000.0, rel=1e-15)
    assert d["b2"] == pytest.approx(600.0 / math.sqrt(25000.0 * 400.0), rel=1e-15)
    assert d["tau"] == pytest.approx(0.03 * w, rel=1e-15)
    assert d["Omega"] == pytest.approx(2 * math.pi * 1.5 / w, rel=1e-15)
    assert d["F0"] == pytest.approx(0.02 * d["Omega"] ** 2, rel=1e-14)
    m = v.model()
    assert m.lam > 0 and m.feedback_sign == -1 and not m.has_saddles


def test_physical_characteristic_roots_are_the_dimensionless_ones_times_omega(tmp_path):
    """Linearised in SI units, M s² + C1 s + k1 = sign (Kp + Kd s) e^{−s T_d}; its roots are ω μ, with μ the
    roots of Eq. (9) for the mapped gains and delay (an independent check of b1, b2, τ and α)."""
    v = vehicle.load(_write(tmp_path, FILE))
    mus = rightmost_roots(v.model(), count=4).roots
    s = v.omega * mus
    p = v.M * s**2 + v.C1 * s + v.k1 - v.sign * (v.Kp + v.Kd * s) * np.exp(-s * v.delay)
    assert np.all(np.abs(p) <= 1e-9 * (v.k1 + v.M * np.abs(s) ** 2))


@pytest.mark.parametrize("text, word", [
    ("[vehicle]\nM = 400.0\n", "lacks k1"),
    ("[vehicle]\nM = 400\nk1 = 2\nk2 = 0\nC1 = 1\nC2 = 0\nmass = 3\n", "no key 'mass'"),
    ("[vehicle]\nM = '400 kg'\nk1 = 2\nk2 = 0\nC1 = 1\nC2 = 0\n", "must be a number in kg"),
    ("[car]\nM = 1\n", "unknown section [car]"),
    ("[road]\nA = 0.1\nf0 = 1\n", "[vehicle] table"),
    (FILE.replace("f0 = 1.5", "f0 = 1.5\nOmega0 = 9.4"), "exactly one of Omega0"),
    (FILE.replace("sign = -1", "sign = 2"), "+1 or -1"),
    (FILE.replace("delay = 0.03", "delay = -0.03"), "delay must be >= 0"),
    (FILE.replace("Kd = 600.0\n", ""), "lacks Kd"),
    (FILE.replace("M = 400.0", "M = -400.0"), "M must be > 0"),
    (FILE.replace("C1 = 1500.0", "C1 = 0.0"), "C1 must be nonzero"),
    (FILE.replace("k2 = 5.0e5", "k2 = nan"), "finite"),
    ("not = [toml", "not valid TOML"),
])
def test_bad_files_are_one_sentence(tmp_path, text, word):
    with pytest.raises(InputError) as exc:
        vehicle.load(_write(tmp_path, text))
    assert word in str(exc.value) and "\n" not in str(exc.value)


def test_missing_and_huge_files_are_refused_unread(tmp_path):
    with pytest.raises(InputError, match="not a readable file"):
        vehicle.load(tmp_path / "nope.toml")
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (vehicle.MAX_FILE_BYTES + 1))
    with pytest.raises(InputError, match="larger than"):
        vehicle.load(big)


def test_a_car_without_road_or_controller(tmp_path):
    v = vehicle.load(_write(tmp_path, FILE.split("[road]")[0]))
    m = v.model()
    assert (m.F0, m.b1, m.b2, m.tau) == (0.0, 0.0, 0.0, 0.0)
    assert not v.has_road and not v.has_control
