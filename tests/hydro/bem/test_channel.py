"""The flume's side walls by images (hydro/bem/channel.py, flume.solve_auh_in_channel), checked against truths.

- The far forms of the images equal Capytaine's own Green function where they should: in deep water at ten widths
  (no evanescent part; the non-wave part falls as R⁻³), and in the flume's 1.2 m at long waves.
- The first-order far form of the tail equals the point-source sums it stands for (summed to convergence).
- The channel's Haskind relation: with only the plane mode propagating along the channel, the radiated power of
  a DOF is what the waves from both ends exert on it, B_jj = (|X_j(+y)|² + |X_j(−y)|²)/(4ρ g c_g W). Open water
  breaks it (a check that can fail).
- A body centred between the walls keeps the symmetry of the channel: no coupling between the DOFs symmetric about
  its axis (sway, heave, roll) and the antisymmetric ones (surge, pitch, yaw).
- The answer converges in the number of images.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hydro.bem import channel
from hydro.bem import flume as bem_flume
from hydro.bem.config import WaterConfig
from hydro.calibration.case import load_case
from hydro.constants import wavenumber

CASE = load_case("configs/calibration/flume_table4.yaml")
W = CASE.flume.width_m if CASE.flume else 1.8
H = CASE.water.depth_m


def _auh(n_profile: int, n_theta: int):  # type: ignore[no-untyped-def]
    return dataclasses.replace(CASE.auh, n_profile=n_profile, n_theta=n_theta)


@pytest.mark.parametrize(("depth", "k0", "n", "tol"), [(math.inf, 1.84, 10, 2e-3), (math.inf, 3.0, -10, 2e-3),
                                                     (H, 0.84, 3, 5e-3), (H, 0.84, -4, 5e-3)])
def test_point_images_equal_capytaine(depth: float, k0: float, n: int, tol: float) -> None:
    water = dataclasses.replace(CASE.water, depth_m=depth)
    z_cg = CASE.z_cg
    s, k, (c, nrm, a) = bem_flume.image_influence(_auh(12, 16), water, z_cg, n, W, k0)
    sp, kp = channel.point_images(c, nrm, c, a, [n], k0, depth, W, channel.mode_coefficient(k0, depth))
    assert np.abs(s - sp).max() < tol * np.abs(s).max()
    assert np.abs(k - kp).max() < tol * np.abs(k).max()
    # and it is not trivially so: the same image on the other side is another matrix
    sq, _ = channel.point_images(c, nrm, c, a, [-n], k0, depth, W, channel.mode_coefficient(k0, depth))
    assert np.abs(s - sq).max() > 10 * tol * np.abs(s).max()


@pytest.mark.parametrize("k0", [0.84, 3.0])
def test_tail_equals_point_sums(k0: float) -> None:
    _, _, (c, nrm, a) = bem_flume.image_influence(_auh(6, 8), CASE.water, CASE.z_cg, 1, W, k0)
    c0 = channel.mode_coefficient(k0, H)
    n0, last = 9, 2000
    st, kt = channel.tail_images(c, nrm, c, a, n0, k0, H, W, c0)
    sp, kp = np.zeros_like(st), np.zeros_like(kt)
    parts_s, parts_k = [], []
    for m in range(n0, last):  # partial sums, averaged over their last quarter (they oscillate about the limit)
        ds, dk = channel.point_images(c, nrm, c, a, [m, -m], k0, H, W, c0)
        sp += ds
        kp += dk
        if m >= 3 * last // 4:
            parts_s.append(sp.copy())
            parts_k.append(kp.copy())
    s_avg, k_avg = np.mean(parts_s, axis=0), np.mean(parts_k, axis=0)
    assert np.abs(st - s_avg).max() < 3e-3 * np.abs(st).max()
    assert np.abs(kt - k_avg).max() < 3e-3 * np.abs(kt).max()


def test_cross_modes_refused() -> None:
    with pytest.raises(ValueError, match="cross-flume mode 1"):
        channel.check_off_mode(math.pi / W + 1e-3, W)
    channel.check_off_mode(math.pi / W + 0.1, W)  # clear of it


def test_image_tiers_keep_point_images_far() -> None:
    exact, point, tail = channel.image_tiers(1.8, 1.2, 1.0, n_exact=1, n_point=8)
    assert exact == [1, -1, 2, -2]  # 4 body sizes: the first point image at 3 × 1.8 = 5.4 m
    assert point[0] == 3 and tail == 9
    with pytest.raises(ValueError, match="wider than the body"):
        channel.image_tiers(0.9, 1.2, 1.0)


@pytest.fixture(scope="module")
def solves() -> dict[str, dict[str, np.ndarray]]:
    omegas = 2 * np.pi / np.array([1.25, 2.5, 3.5])
    heads = np.array([0.5 * np.pi, -0.5 * np.pi])
    auh = _auh(12, 16)
    return {"omegas": {"w": omegas},
            "walls": bem_flume.solve_auh_in_channel(auh, CASE.water, CASE.z_cg, omegas, heads, W),
            "finer": bem_flume.solve_auh_in_channel(auh, CASE.water, CASE.z_cg, omegas[:1], heads, W, n_exact=3,
                                              n_point=16),
            "open": bem_flume.solve_auh_in_channel(auh, CASE.water, CASE.z_cg, omegas, heads, None)}


def _haskind_ratio(d: dict[str, np.ndarray], i: int, omega: float, dof: int, water: WaterConfig) -> float:
    k = wavenumber(omega, water.depth_m, water.g_m_s2)
    cg = omega / (2 * k) * (1 + 2 * k * water.depth_m / math.sinh(2 * k * water.depth_m))
    x = d["froude_krylov"][i] + d["diffraction"][i]
    return float(d["damping"][i, dof, dof] * 4 * water.rho_kg_m3 * water.g_m_s2 * cg * W
                 / (abs(x[0, dof]) ** 2 + abs(x[1, dof]) ** 2))


def test_channel_haskind_relation(solves: dict[str, dict[str, np.ndarray]]) -> None:
    omegas = solves["omegas"]["w"]
    checked = [(i, dof) for i in range(len(omegas)) for dof in (1, 2)] + [(0, 3)]  # roll: where it radiates
    for i, dof in checked:
        assert _haskind_ratio(solves["walls"], i, omegas[i], dof, CASE.water) == pytest.approx(1.0, abs=0.035)
    # open water radiates in all directions, not along a channel: the relation fails there
    off = [abs(_haskind_ratio(solves["open"], i, omegas[i], dof, CASE.water) - 1.0) for i, dof in checked]
    assert max(off) > 0.2


def test_channel_symmetry(solves: dict[str, dict[str, np.ndarray]]) -> None:
    d = solves["walls"]
    sym, anti = [1, 2, 3], [0, 4, 5]
    for key in ("added_mass", "damping"):
        m = d[key]
        scale = np.abs(m).max()
        assert np.abs(m[:, sym][:, :, anti]).max() < 1e-6 * scale, key
        # and the walls do change the symmetric group (heave damping by tens of per cent at these periods)
    assert np.abs(d["damping"][:, 2, 2] - solves["open"]["damping"][:, 2, 2]).max() > 0.1 * np.abs(
        solves["open"]["damping"][:, 2, 2]).max()


def test_images_converge(solves: dict[str, dict[str, np.ndarray]]) -> None:
    a, b = solves["walls"], solves["finer"]
    for key in ("added_mass", "damping"):
        for j in range(6):  # each DOF against its own size (roll's are a thirtieth of heave's)
            ref = abs(b[key][0, j, j])
            assert abs(a[key][0, j, j] - ref) < 5e-3 * ref + 1e-6 * np.abs(b[key][0]).max(), (key, j)


def test_antisymmetric_dofs_radiate_into_the_first_cross_mode() -> None:
    """Surge and pitch are antisymmetric about the channel's axis: between the cross modes 1 and 3 (π < k₀W < 3π)
    they radiate into mode 1, sin(πx/W) e^{±iκy}, κ² = k₀² − (π/W)², whose flux is ½ρgA² c_g (κ/k₀) W/2; so
    B_jj = (k₀/κ)(|X⁽¹⁾(+)|² + |X⁽¹⁾(−)|²)/(2ρ g c_g W), X⁽¹⁾ that mode's load, (X(β₁) − X(π − β₁))/(2i) of the two
    plane waves k₀(cos β, sin β) = (±π/W, κ). Images translated but not mirrored (a periodic row of bodies) pass
    the plane-mode tests and fail this one."""
    water = CASE.water
    omega = 2 * math.pi / 1.25
    k0 = wavenumber(omega, water.depth_m, water.g_m_s2)
    assert math.pi < k0 * W < 3 * math.pi
    kappa = math.sqrt(k0 * k0 - (math.pi / W) ** 2)
    b1 = math.atan2(kappa, math.pi / W)
    heads = np.array([b1, math.pi - b1, -b1, -(math.pi - b1)])
    d = bem_flume.solve_auh_in_channel(_auh(12, 16), water, CASE.z_cg, np.array([omega]), heads, W)
    x = d["froude_krylov"][0] + d["diffraction"][0]
    up, down = (x[0] - x[1]) / 2j, (x[2] - x[3]) / 2j
    cg = omega / (2 * k0) * (1 + 2 * k0 * water.depth_m / math.sinh(2 * k0 * water.depth_m))
    for dof in (0, 4):  # surge, pitch (yaw: a body of revolution has neither its load nor its damping)
        ratio = (d["damping"][0, dof, dof] * 2 * water.rho_kg_m3 * water.g_m_s2 * cg * W * kappa / k0
                 / (abs(up[dof]) ** 2 + abs(down[dof]) ** 2))
        assert ratio == pytest.approx(1.0, abs=0.03), dof


def test_antisymmetric_dofs_do_not_radiate_below_the_first_cross_mode(solves: dict[str, dict[str, np.ndarray]]
                                                                      ) -> None:
    """Below k₀W = π only the plane mode propagates, and surge (antisymmetric) cannot feed it: its damping, in open
    water that of its sway twin, vanishes between the walls. (Pitch's is as small as the solver's noise already
    in open water at these periods.)"""
    omegas = solves["omegas"]["w"]
    checked = 0
    for i, w in enumerate(omegas):
        if wavenumber(w, CASE.water.depth_m, CASE.water.g_m_s2) * W < math.pi:
            assert abs(solves["walls"]["damping"][i, 0, 0]) < 0.01 * solves["open"]["damping"][i, 0, 0]
            checked += 1
    assert checked == 2
