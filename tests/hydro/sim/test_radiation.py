import math

import numpy as np
import pytest
from scipy import integrate

from hydro.sim.radiation import added_mass_infinite, retardation

B0, W0 = 3.0, 1.2  # synthetic damping B(ω) = B0 ω² exp(−ω²/ω0²)


def b_of(w):
    return B0 * w**2 * np.exp(-((w / W0) ** 2))


def k_exact(t):
    # (2/π) ∫ B0 ω² e^{−ω²/ω0²} cos ωt dω = B0 ω0³ (1 − ω0² t²/2) e^{−ω0² t²/4} / (2√π)
    return B0 * W0**3 * (1 - W0**2 * t**2 / 2) * np.exp(-(W0**2) * t**2 / 4) / (2 * math.sqrt(math.pi))


def test_retardation_of_a_known_damping():
    w = np.linspace(0.05, 6.0, 240)
    t = np.linspace(0.0, 15.0, 151)
    k = retardation(w, b_of(w), t)
    assert np.allclose(k, k_exact(t), atol=2e-3 * abs(k_exact(0.0)))


def test_retardation_keeps_trailing_shape():
    w = np.linspace(0.1, 4.0, 50)
    b = np.stack([b_of(w), 2 * b_of(w)], axis=1)[:, :, None] * np.ones((1, 1, 3))  # (n, 2, 3)
    k = retardation(w, b, np.array([0.0, 1.0]))
    assert k.shape == (2, 2, 3)
    assert np.allclose(k[:, 1], 2 * k[:, 0])


def test_infinite_frequency_added_mass_is_recovered():
    """A(ω) built from A∞ and K by an independent quadrature; Ogilvie's relation gives A∞ back."""
    a_inf = 50.0
    w = np.linspace(0.2, 3.5, 34)  # the database's grid

    def a_of(om):
        val, _ = integrate.quad(lambda t: k_exact(t), 0.0, 60.0, weight="sin", wvar=om, limit=400)
        return a_inf - val / om

    a = np.array([a_of(om) for om in w])
    res = added_mass_infinite(w, a, b_of(w))
    assert res.value == pytest.approx(a_inf, rel=2e-3)
    assert res.spread < 2e-3 * a_inf


@pytest.mark.parametrize("z", [-2.0, -0.6])
def test_on_the_shipped_database(default_db, z):
    """The AUH alone (0.2–12 rad/s): Ogilvie's A∞ (Kramers–Kronig, from A and B) is consistent across the stored
    frequencies and agrees with Capytaine's infinite-frequency solve, an independent problem."""
    w, a, b, a_inf = default_db.alone_radiation(z)
    res = added_mass_infinite(w, a, b)
    for i in (0, 2, 3):  # surge, heave, roll
        spread = res.spread[i, i] / res.value[i, i]
        gap = res.value[i, i] / a_inf[i, i] - 1.0
        print(f"z {z}: A∞[{i},{i}] = {res.value[i, i]:.3f} (solved {a_inf[i, i]:.3f}, {100 * gap:+.2f} %), "
              f"spread of the estimates {100 * spread:.2f} %")
        assert spread < 0.02
        assert abs(gap) < 0.005  # measured: within 0.005 % at both depths
    assert res.value[2, 2] < a[:, 2, 2].max()  # the heave added mass falls toward its infinite-frequency value
