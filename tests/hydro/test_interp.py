"""Interpolation weights on the database's axes: polynomial exactness, the truth an interpolant must keep."""

import numpy as np
import pytest

from hydro.interp import bicubic, cubic_weights, hermite_axis, hermite_weights


def _apply(axis, value, weights):
    idx, w = weights(axis, value)
    return lambda f: float(np.dot(w, f(axis[idx])))


@pytest.mark.parametrize("value", [0.13, 1.5, 2.71, 4.02])
def test_hermite_is_catmull_rom_on_a_uniform_axis(value):
    axis = np.linspace(0.0, 5.0, 11)
    i1, w1 = hermite_weights(axis, value)
    i2, w2 = cubic_weights(axis, value)
    f = np.sin(1.3 * axis) + axis**2
    if 1.0 < value < 4.0:  # away from the ends, where the two treat the missing neighbour differently
        assert np.dot(w1, f[i1]) == pytest.approx(np.dot(w2, f[i2]), rel=1e-12)


def test_hermite_reproduces_quadratics_on_a_non_uniform_axis():
    axis = np.array([-8.0, -5.0, -3.5, -3.25, -3.0, -2.7, -2.4, -2.1, -1.8, -1.5, -1.2, 0.0])
    rng = np.random.default_rng(3)
    for value in rng.uniform(-8.0, 0.0, 60):  # the end intervals too (parabolic end slopes)
        interp = _apply(axis, value, hermite_weights)
        for f in (lambda x: np.ones_like(x), lambda x: x, lambda x: 2.0 - x + 0.7 * x**2):
            assert interp(f) == pytest.approx(float(f(np.array([value]))[0]), rel=1e-12, abs=1e-12)
    for j, value in enumerate(axis):  # at the nodes, the data
        idx, w = hermite_weights(axis, value)
        assert np.dot(w, np.eye(len(axis))[idx]) == pytest.approx(np.eye(len(axis))[j], abs=1e-12)


def test_hermite_axis_matches_the_weights_and_converges():
    x = np.array([0.2, 0.4, 0.6, 1.0, 1.4, 1.6, 1.8, 2.0])
    x_new = np.linspace(0.2, 2.0, 19)
    f = np.sin(2.0 * x)[:, None] * np.array([1.0, -2.0])
    out = hermite_axis(f, x, x_new, axis=0)
    for n, xn in enumerate(x_new):
        expected = _apply(x, xn, hermite_weights)(lambda v: np.sin(2.0 * v)) * np.array([1.0, -2.0])
        assert out[n] == pytest.approx(expected)
    fine = np.linspace(0.2, 2.0, 31)
    errs = [np.abs(hermite_axis(np.sin(2.0 * ax), ax, x_new, 0) - np.sin(2.0 * x_new)).max()
            for ax in (np.linspace(0.2, 2.0, 11), fine)]
    assert errs[1] < errs[0] / 8  # third order or better: (10/30)³ = 1/27


def test_hermite_weights_on_a_single_node_axis():
    idx, w = hermite_weights(np.array([-2.0]), -2.0)
    assert np.dot(w, np.array([7.0])[idx]) == pytest.approx(7.0)


def test_bicubic_reproduces_a_product_of_quadratics_with_trailing_axes():
    """Separable Catmull–Rom is exact for a product of quadratics in x and y, for each trailing value alike."""
    x, y = np.linspace(-2.0, 3.0, 11), np.linspace(0.0, 4.0, 9)
    scale = np.array([[1.0, -2.0, 0.5], [3.0 + 1j, 0.0, -1j]])  # trailing axes (2, 3), complex

    def f(xx, yy):
        return (1.0 + xx - 0.3 * xx**2) * (2.0 - yy + 0.5 * yy**2)

    values = f(x[:, None], y[None, :])[:, :, None, None] * scale[None, None]
    for px, py in ((0.37, 1.61), (-1.2, 2.9), (2.1, 0.8)):
        got = bicubic(values, cubic_weights(x, px), cubic_weights(y, py))
        assert got.shape == scale.shape
        assert np.allclose(got, f(px, py) * scale, rtol=1e-12, atol=1e-12)
    assert np.ndim(bicubic(values[:, :, 0, 0], cubic_weights(x, 0.37), cubic_weights(y, 1.61))) == 0
