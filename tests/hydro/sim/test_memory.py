"""The seakeeping layer's memory fit (hydro.sim.memory): zero at zero frequency, passive, stable, and a good fit."""

import numpy as np
import pytest

from hydro.sim import memory as M


def _synthetic(omega):
    """A passive 6 × 6 radiation problem of two resonances (B ≥ 0, causal A by construction)."""
    s, wd = np.array([0.4, 0.9]), np.array([2.0, 4.5])
    h = M.basis(omega, s, wd)
    c = np.zeros((2, 6, 6))
    c[0] = np.diag([3.0, 3.0, 20.0, 0.01, 0.01, 0.0])
    c[0][0, 4] = c[0][4, 0] = 0.1
    c[1] = np.diag([1.0, 1.0, 8.0, 0.002, 0.002, 0.0])
    k = np.einsum("nj,jab->nab", h, c)
    return k.real, k.imag / omega[:, None, None]


def test_basis_is_zero_at_zero_frequency_passive_and_decays():
    s, wd = M.poles()
    w = np.concatenate([[1e-12], np.geomspace(1e-3, 1e3, 400)])
    h = M.basis(w, s, wd)
    assert np.abs(h[0]).max() < 1e-10  # h_j(0) = 0 (|h_j| = ω/ω_j² near 0): no steady memory force
    assert h.real.min() >= 0.0  # each band-pass is passive
    assert np.abs(h[-1]).max() < 0.02  # and decays like 1/ω
    assert np.all(s > 0.0)  # stable poles


def test_fit_recovers_a_synthetic_passive_problem():
    w = np.linspace(0.2, 8.0, 60)
    b, a_rel = _synthetic(w)
    a_inf = np.diag([30.0, 30.0, 280.0, 8.7, 8.7, 0.0])
    fit = M.fit_memory(w, a_rel + a_inf, b, a_inf)
    k = M.memory_response(fit, w)
    # fixed poles (ζ = 0.1) against resonances of ζ ≈ 0.2: 10.5 % of the peak in heave is this fit's accuracy on
    # coefficients (the motion RAO it gives is the real judge: tests/hydro/sim/test_model.py)
    for d in (0, 2, 3):
        assert np.abs(k.real[:, d, d] - b[:, d, d]).max() < 0.12 * np.abs(b[:, d, d]).max()
    # passive everywhere, also off the fitted band, and exactly zero at zero frequency
    wide = np.geomspace(1e-4, 1e3, 300)
    kw = M.memory_response(fit, wide)
    assert min(np.linalg.eigvalsh(0.5 * (x + x.T)).min() for x in kw.real) > -1e-10
    assert np.abs(M.memory_response(fit, np.array([1e-12]))).max() < 1e-9
    assert all(np.linalg.eigvalsh(c).min() > -1e-10 for c in fit.coeff)


def test_extend_band_holds_the_ship_increment_and_continues_with_the_auh_alone():
    w = np.linspace(0.5, 3.5, 7)
    wa = np.linspace(0.5, 10.0, 20)
    a_al = np.broadcast_to(np.eye(6) * 10.0, (20, 6, 6)).copy()
    b_al = np.broadcast_to(np.eye(6), (20, 6, 6)) * np.exp(-((wa - 4.0) ** 2))[:, None, None]
    a = np.broadcast_to(np.eye(6) * 11.0, (7, 6, 6)).copy()  # the ship adds 1 kg
    b = np.interp(w, wa, np.exp(-((wa - 4.0) ** 2)))[:, None, None] * np.eye(6) * 2.0  # and doubles B at the top
    we, ae, be, ainf = M.extend_band(w, a, b, wa, a_al, b_al, np.eye(6) * 9.5, omega_max=8.0)
    assert we[-1] == pytest.approx(wa[wa <= 8.0][-1]) and np.all(np.diff(we) > 0)
    assert ainf[0, 0] == pytest.approx(10.5)  # the alone A∞ plus the increment at the top of the band
    assert ae[-1, 0, 0] == pytest.approx(11.0)
    top = np.exp(-((we[len(w):] - 4.0) ** 2))
    assert be[len(w):, 0, 0] == pytest.approx(2.0 * top, rel=1e-9)  # ΔB scaled with the AUH alone's damping


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="damping_ratio"):
        M.poles(damping_ratio=1.0)
    with pytest.raises(ValueError, match="omegas"):
        M.fit_memory(np.array([1.0, 0.5, 2.0]), np.zeros((3, 6, 6)), np.zeros((3, 6, 6)), np.zeros((6, 6)))


def test_the_time_domain_kernel_is_the_fitted_frequency_response():
    """K(t) of the states (what the kernel integrates), transformed by quadrature, gives h_j(iω): two routes agree."""
    from scipy import integrate

    s, wd = np.array([0.3]), np.array([2.1])
    fit = M.MemoryFit(s, wd, np.eye(6)[None], np.zeros((6, 6)), np.ones((6, 6)), np.ones((6, 6)))
    for w in (0.2, 1.0, 2.1, 5.0):
        re, _ = integrate.quad(lambda t: M.memory_kernel(fit, np.array([t]))[0, 0, 0], 0, 200, weight="cos", wvar=w,
                               limit=800)
        im, _ = integrate.quad(lambda t: M.memory_kernel(fit, np.array([t]))[0, 0, 0], 0, 200, weight="sin", wvar=w,
                               limit=800)
        assert complex(re, -im) == pytest.approx(complex(M.basis(np.array([w]), s, wd)[0, 0]), rel=1e-6)
    # and its integral over all time (the zero-frequency value) vanishes
    total, _ = integrate.quad(lambda t: M.memory_kernel(fit, np.array([t]))[0, 0, 0], 0, 200, limit=800)
    assert abs(total) < 1e-9


def _eigh_projection(c):
    """The nearest PSD matrix by LAPACK's eigen-decomposition (an implementation independent of the fit's)."""
    w, v = np.linalg.eigh(0.5 * (c + c.T))
    return (v * np.clip(w, 0.0, None)) @ v.T


def test_psd_projection_is_the_eigen_clipped_matrix():
    rng = np.random.default_rng(3)
    cases = []
    for _ in range(20):
        x = rng.normal(size=(6, 6))
        cases.append(x + x.T)  # indefinite
    g = rng.normal(size=(6, 3))
    cases.append(g @ g.T)  # rank 3, on the cone's boundary
    cases.append(-(g @ g.T))  # negative semi-definite: projects to zero
    cases.append(np.diag([1e4, 1e-4, 0.0, -1e-8, 3.0, 3.0]))  # scales far apart, a repeated eigenvalue
    for c in cases:
        ref = _eigh_projection(c)
        out = M._nearest_psd(c)
        assert np.abs(out - ref).max() < 1e-12 * max(1.0, np.abs(c).max())
        assert np.allclose(out, out.T, atol=0.0)
        assert np.linalg.eigvalsh(out).min() > -1e-12 * max(1.0, np.abs(c).max())


def test_constrained_least_squares_is_optimal():
    """The fit's solver against the optimality of a projected-gradient fixed point, checked with LAPACK's projection.

    At the constrained minimum C*, C* = P(C* − t ∇) for any step t: one more projected-gradient step, done with an
    independent projection, does not move it (to the solver's convergence).
    """
    rng = np.random.default_rng(5)
    design = rng.normal(size=(40, 4))
    target = rng.normal(size=(40, 6, 6))
    c = M._psd_least_squares(design, target)
    g = design.T @ design
    rhs = np.einsum("rj,rab->jab", design, 0.5 * (target + np.swapaxes(target, 1, 2)))
    grad = np.einsum("jk,kab->jab", g, c) - rhs
    t = 1.0 / np.linalg.eigvalsh(g)[-1]
    moved = np.array([_eigh_projection(c[j] - t * grad[j]) for j in range(len(c))])
    assert np.abs(moved - c).max() < 1e-6 * np.abs(c).max()
    assert all(np.linalg.eigvalsh(cj).min() > -1e-12 for cj in c)
    # and it beats the unconstrained solution projected afterwards (a feasible, generally suboptimal point)
    free = np.linalg.lstsq(design, target.reshape(40, 36), rcond=None)[0].reshape(4, 6, 6)
    proj = np.array([_eigh_projection(f) for f in free])

    def cost(x):
        return np.sum((np.einsum("rj,jab->rab", design, x) - 0.5 * (target + np.swapaxes(target, 1, 2))) ** 2)

    assert cost(c) <= cost(proj) + 1e-9


def test_psd_projection_keeps_its_accuracy_at_extreme_scales():
    rng = np.random.default_rng(9)
    x = rng.normal(size=(6, 6))
    x = x + x.T
    for scale in (1e-170, 1e160):
        out = M._nearest_psd(x * scale)
        assert np.abs(out / scale - _eigh_projection(x)).max() < 1e-12 * np.abs(x).max()
    assert not M._nearest_psd(np.zeros((6, 6))).any()


def test_the_fit_solver_equals_fista_with_lapack_projections():
    """The numba solver (Jacobi started from the last eigenvectors, thousands of calls) against the same FISTA with
    a fresh LAPACK eigen-decomposition at every projection: the same iterates to rounding."""
    rng = np.random.default_rng(11)
    design = rng.normal(size=(60, 8))
    target = rng.normal(size=(60, 6, 6))
    g = design.T @ design
    rhs = np.einsum("rj,rab->jab", design, 0.5 * (target + np.swapaxes(target, 1, 2)))
    step = 1.0 / np.linalg.eigvalsh(g)[-1]
    c, yk, tk = np.zeros_like(rhs), np.zeros_like(rhs), 1.0
    for _ in range(M.FIT_ITERATIONS):
        grad = np.einsum("jk,kab->jab", g, yk) - rhs
        c_new = np.array([_eigh_projection(m) for m in yk - step * grad])
        t_new = 0.5 * (1.0 + np.sqrt(1.0 + 4.0 * tk * tk))
        yk = c_new + ((tk - 1.0) / t_new) * (c_new - c)
        c, tk = c_new, t_new
    got = M._psd_least_squares(design, target)
    assert np.abs(got - c).max() < 1e-10 * np.abs(c).max()


def test_non_finite_fit_data_are_refused():
    w = np.linspace(0.2, 8.0, 20)
    b, a_rel = _synthetic(w)
    b[3, 2, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        M.fit_memory(w, a_rel, b, np.zeros((6, 6)))
