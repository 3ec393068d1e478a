import math

import pytest

from hydro import constants as C


def test_deep_water_dispersion():
    assert C.wavenumber(1.0) == pytest.approx(1.0 / C.G)
    # λ = 2πg/ω² for ω = 2π/10 s: 156.1 m (textbook deep-water value for a 10 s wave)
    k = C.wavenumber(2 * math.pi / 10.0)
    assert 2 * math.pi / k == pytest.approx(156.1, abs=0.1)


def test_finite_depth_dispersion_satisfies_relation():
    for omega, h in ((0.5, 1.2), (2.0, 1.2), (1.0, 30.0), (0.2, 5.0)):
        k = C.wavenumber(omega, h)
        assert C.G * k * math.tanh(k * h) == pytest.approx(omega**2, rel=1e-10)
        assert k > omega**2 / C.G  # shallower water: shorter waves


def test_shallow_water_limit():
    # kh ≪ 1: ω ≈ k √(gh)
    k = C.wavenumber(0.05, 2.0)
    assert 0.05 / k == pytest.approx(math.sqrt(C.G * 2.0), rel=1e-3)


@pytest.mark.parametrize("omega, depth, match", [(0.0, math.inf, "omega"), (-1.0, math.inf, "omega"),
                                                 (1.0, -3.0, "depth"), (1.0, 0.0, "depth")])
def test_dispersion_bad_input(omega, depth, match):
    with pytest.raises(ValueError, match=match):
        C.wavenumber(omega, depth)


def test_unit_conversions():
    assert C.kn2ms(1.0) == pytest.approx(0.514444, rel=1e-5)
    assert C.deg2rad(180.0) == pytest.approx(math.pi)
    assert C.rad2deg(math.pi / 2) == pytest.approx(90.0)
    assert C.KGF * 50 == pytest.approx(490.33, rel=1e-4)
