"""The passivity projection of an assembled damping matrix (hydro/bem/coefficients.py)."""

import numpy as np
import pytest

from hydro.bem.coefficients import nearest_passive


def test_nearest_passive():
    psd = np.array([[2.0, 0.5], [0.5, 1.0]])
    assert np.array_equal(nearest_passive(psd), psd)
    bad = np.array([[1.0, 0.0], [0.0, -0.1]])
    fixed = nearest_passive(bad)
    assert np.linalg.eigvalsh(fixed).min() >= -1e-15
    assert fixed[0, 0] == pytest.approx(1.0) and fixed[1, 1] == pytest.approx(0.0, abs=1e-15)
    skew = np.array([[0.0, 1.0], [-1.0, -0.2]])  # the antisymmetric part (gyroscopic) is kept
    out = nearest_passive(skew)
    assert np.allclose(out - out.T, skew - skew.T)
