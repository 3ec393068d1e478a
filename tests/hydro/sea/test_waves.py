import math

import numpy as np
import pytest

from hydro.sea.spectra import jonswap, pierson_moskowitz, spectrum

W = np.linspace(0.01, 60.0, 300001)


@pytest.mark.parametrize("hs, tp", [(1.0, 5.0), (2.5, 9.0), (0.3, 3.0)])
def test_pm_moments(hs, tp):
    s = pierson_moskowitz(W, hs, tp)
    m0 = np.trapezoid(s, W)
    assert 4 * math.sqrt(m0) == pytest.approx(hs, rel=2e-3)
    assert W[np.argmax(s)] == pytest.approx(2 * math.pi / tp, rel=2e-3)
    # Bretschneider: mean period T1 = 2π m0/m1 = 0.772 Tp (closed form Γ(3/4)-based: 0.7718)
    m1 = np.trapezoid(W * s, W)
    assert 2 * math.pi * m0 / m1 == pytest.approx(0.7718 * tp, rel=3e-3)


@pytest.mark.parametrize("gamma", [1.0, 3.3, 7.0])
def test_jonswap_moments_and_peak(gamma):
    s = jonswap(W, 2.0, 8.0, gamma)
    assert 4 * math.sqrt(np.trapezoid(s, W)) == pytest.approx(2.0, rel=2e-3)
    assert W[np.argmax(s)] == pytest.approx(2 * math.pi / 8.0, rel=3e-3)
    if gamma == 1.0:
        assert np.allclose(s, pierson_moskowitz(W, 2.0, 8.0), rtol=1e-3, atol=1e-9)
    else:
        assert s.max() > pierson_moskowitz(W, 2.0, 8.0).max()  # sharper peak


def test_bad_inputs():
    with pytest.raises(ValueError, match=r"tp_s = 0.1 is outside the allowed range \[0.5, 40\]"):
        pierson_moskowitz(W, 1.0, 0.1)
    with pytest.raises(ValueError, match=r"gamma = 0.5"):
        jonswap(W, 1.0, 5.0, 0.5)
    with pytest.raises(ValueError, match=r"spectrum = 'bretschneider'; allowed: 'pm', 'jonswap'"):
        spectrum("bretschneider", W, 1.0, 5.0)


def test_zero_frequency_is_zero():
    assert pierson_moskowitz(np.array([0.0]), 1.0, 5.0)[0] == 0.0
