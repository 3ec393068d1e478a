"""The plain-numpy twin of the numba kernel (:mod:`hydro.sim.kernel`): one simulation's steps, written to be read.

An independent check of the kernel, written from the two-layer model's equations (docs/physics.md, *Time domain*)
as matrix products, with no numba and nothing taken from the kernel but its public constants. It follows the
kernel's integration scheme step by step, so the two agree to rounding (``tests/hydro/sim/test_reference.py``):

1. re-interpolate the coefficients and the loads' gradient (:func:`refresh`) when the seakeeping reference x_s
   has moved ``refresh_m`` or left the box where that gradient holds; between, the loads are carried along it to
   a point that follows x_s with ``follow_m`` of play in steps of ``follow_step_m`` (:func:`loads_along`);
2. advance the actuators (:func:`actuate`): thrust and vectoring angle by first-order lags, engine volumes by
   their clipped rates; their body wrench τ;
3. the wave sums at mid-step (:func:`wave_sums`): each phasor P_c turned by e^{iω dt/2} and by e^{iδ/2},
   δ = −k·Δx_s the phase along the seakeeping reference's predicted move ω_s (f₂ − x_s) dt (e^{iδ} by its Taylor
   series: 2nd order at mid-step, 3rd at the end), the load τ_wave = Re Σ X_c P_c and Newman's slowly varying
   Stokes drift U_s = Re(W̄ V);
4. the memory force μ = Σ_j C_j (x_c,j − (σ_j/ω_j) x_s,j) of the states propagated exactly over dt/2 with ξ̇ held;
5. RK4 of the 45 rigid-body states (:func:`rigid_rhs`) with τ_wave, U_s, μ and τ held;
6. the memory states over the step, exact for ξ̇ linear between its ends; q̄ renormalised;
7. the exact phases θ_c advanced by ω dt along x_s's actual move, the phasors reset to a e^{iθ} every
   :data:`RESYNC_STEPS` steps.
"""

from __future__ import annotations

import math

import numpy as np

from hydro.constants import DEEP_KH
from hydro.sim.kernel import (
    FREE,
    HL,
    N_POSE,
    N_RIGID,
    RAD0,
    RESYNC_STEPS,
    SLOW_MARGIN_M,
    STATUS_LEFT_TABLE,
    STATUS_NONFINITE,
    STATUS_OK,
    TR_RS,
    TR_WS,
    XS,
    XS_F,
)
from hydro.sim.kinematics import rotation_matrix
from hydro.sim.lookup import BOX_MARGIN_M
from hydro.sim.model import SimModel, SimState

TABLE_TOL = 1e-6
"""How far (m) the slow position may lie outside the table's axes (an axis of one node holds at any position)."""


# ---------------------------------------------------------------------------------------------- small helpers


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a ⊗ b of quaternions (w, x, y, z)."""
    va, vb = a[1:], b[1:]
    return np.concatenate([[a[0] * b[0] - va @ vb], a[0] * vb + b[0] * va + np.cross(va, vb)])


def heading_turn(rot: np.ndarray) -> np.ndarray:
    """T(ψ̄) (6, 6): the turn about z by the heading of the body's x axis (its horizontal projection), both triads."""
    c, s = rot[0, 0], rot[1, 0]
    n = math.hypot(c, s)
    c, s = (c / n, s / n) if n > 1e-9 else (1.0, 0.0)
    t3 = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    t = np.zeros((6, 6))
    t[:3, :3] = t[3:, 3:] = t3
    return t


def depth_decay(k: np.ndarray, z: float, depth: float) -> np.ndarray:
    """f(z) of a linear wave's potential: e^{kz} in deep water (kh > 20), cosh k(z + h) / cosh kh."""
    if math.isinf(depth):
        return np.exp(k * z)
    deep = k * depth > DEEP_KH
    ks = np.where(deep, 0.0, k)  # the deep branch is taken there: no overflow in the other
    return np.where(deep, np.exp(k * z), np.cosh(ks * (z + depth)) / np.cosh(ks * depth))


def stokes_decay(k: np.ndarray, z: float, depth: float) -> np.ndarray:
    """Depth factor of the Stokes drift U_s = a²ωk · f_s: e^{2kz} (kh > 20), cosh 2k(z + h) / (2 sinh² kh)."""
    if math.isinf(depth):
        return np.exp(2.0 * k * z)
    deep = k * depth > DEEP_KH
    ks = np.where(deep, 1.0 / depth, k)
    return np.where(deep, np.exp(2.0 * k * z), np.cosh(2.0 * ks * (z + depth)) / (2.0 * np.sinh(ks * depth) ** 2))


def depth_slope(k: np.ndarray, z: float, depth: float) -> np.ndarray:
    """f'(z)/f(z) of :func:`depth_decay`: k, or k tanh k(z + h)."""
    if math.isinf(depth):
        return np.asarray(k, dtype=float).copy()
    return np.where(k * depth > DEEP_KH, k, k * np.tanh(k * (z + depth)))


def stokes_log_slope(k: np.ndarray, z: float, depth: float) -> np.ndarray:
    """d/dz ln of :func:`stokes_decay`: 2k, or 2k tanh 2k(z + h)."""
    if math.isinf(depth):
        return 2.0 * np.asarray(k, dtype=float)
    return np.where(k * depth > DEEP_KH, 2.0 * k, 2.0 * k * np.tanh(2.0 * k * (z + depth)))


def axis_weights(ax: np.ndarray, v: float) -> tuple[slice, np.ndarray]:
    """The nodes of ``ax`` around v (a slice) and their linear weights, clamped at the axis' ends."""
    n = len(ax)
    if n == 1:
        return slice(0, 1), np.ones(1)
    i = int(np.clip(np.searchsorted(ax, v, side="left") - 1, 0, n - 2))
    t = min(max((v - ax[i]) / (ax[i + 1] - ax[i]), 0.0), 1.0)
    return slice(i, i + 2), np.array([1.0 - t, t])


def propagators(model: SimModel) -> dict[str, np.ndarray]:
    """Per-step constants: the phasors' turns in time and the memory poles' exact propagators (λ = −σ + iω_d).

    For u linear over a time τ, u = u₀ + a s: z ← e^{λτ} z + (e^{λτ} − 1)/λ u₀ + (e^{λτ} − 1 − λτ)/λ² a; over dt/2
    ("eh", "gh", "hh") and over dt ("e", "g", "h").
    """
    dt = model.sim_dt
    lam = -model.sigma + 1j * model.omega_d
    eh, ef = np.exp(0.5 * dt * lam), np.exp(dt * lam)
    return {"half_turn": np.exp(0.5j * dt * model.omega), "full_turn": np.exp(1j * dt * model.omega),
            "kx": model.k * model.cos_b, "ky": model.k * model.sin_b,
            "eh": eh, "gh": (eh - 1.0) / lam, "hh": (eh - 1.0 - 0.5 * lam * dt) / lam**2,
            "e": ef, "g": (ef - 1.0) / lam, "h": (ef - 1.0 - lam * dt) / lam**2,
            "ratio": model.sigma / model.omega_d}


# ---------------------------------------------------------------------------------------------- the coefficients


def _inside(m: SimModel, p: np.ndarray, tol: float = TABLE_TOL) -> bool:
    """Whether p lies within the table's axes (above its top layer up to ``z_hold``), give or take ``tol`` (m)."""
    for ax, v, top in ((m.xs, p[0], m.xs[-1]), (m.ys, p[1], m.ys[-1]), (m.zs, p[2], max(m.zs[-1], m.z_hold))):
        if len(ax) > 1 and (v < ax[0] - tol or v > top + tol):
            return False
    return True


def refresh_radiation(model: SimModel, state: SimState, b: int, p: np.ndarray) -> bool:
    """Interpolate A∞, the memory residues and the mean drift at p into simulation b's cache.

    Sets ainf, cr, minv, dre and ref_rad.
    Trilinear in position for A∞ and the residues; the ship's share of the mean drift bilinear in x, y and linear
    over its depth layers (f(z)² divided out). False, with the cache untouched, if p is outside the table.
    """
    m = model
    p = np.array(p, dtype=float)
    if not _inside(m, p):
        return False
    sx, wx = axis_weights(m.xs, p[0])
    sy, wy = axis_weights(m.ys, p[1])
    sz, wz = axis_weights(m.zs, min(p[2], m.zs[-1]))
    w3 = wx[:, None, None] * wy[None, :, None] * wz[None, None, :]
    c = slice(*state.active[b])
    if m.drift.shape[0]:
        sl, wl = axis_weights(m.drift_z, float(p[2]))
        w3d = wx[:, None, None] * wy[None, :, None] * wl[None, None, :]
        state.dre[b, c] = np.einsum("ijl,ijlcd->cd", w3d, m.drift[sx, sy, sl][:, :, :, c])
    state.ainf[b] = np.einsum("ijk,ijkde->de", w3, m.a_inf[sx, sy, sz])
    residues = np.einsum("ijk,ijkqde->qde", w3, m.rad[sx, sy, sz])  # C_j (J, 6, 6)
    state.cr[b] = residues.transpose(1, 0, 2).reshape(6, -1)  # cr[d, 6j + e] = C_j[d, e]
    state.minv[b] = np.linalg.inv(state.mrb[b] + state.ainf[b])
    state.ref_rad[b] = p
    return True


def axis_slopes(ax: np.ndarray, v: float) -> np.ndarray:
    """d/dv of :func:`axis_weights` (on a node, the cell below it; zero where clamped or for one node)."""
    n = len(ax)
    if n == 1:
        return np.zeros(1)
    i = int(np.clip(np.searchsorted(ax, v, side="left") - 1, 0, n - 2))
    if v < ax[0] or v > ax[-1]:
        return np.zeros(2)
    g = 1.0 / (ax[i + 1] - ax[i])
    return np.array([-g, g])


def gradient_box(m: SimModel, p: np.ndarray) -> np.ndarray:
    """(6,) x lo, hi, y lo, hi, z lo, hi: the box around p in which the loads are one smooth function of p.

    The table's cell around p cut by the hull box's planes (above the top layer: from it up), widened by
    ``BOX_MARGIN_M``, but not beyond the table's ends (and ``z_hold``) by more.
    """
    out = []
    for ax, v, half in ((m.xs, p[0], m.hull[0]), (m.ys, p[1], m.hull[1]), (m.zs, p[2], None)):
        lo, hi = -math.inf, math.inf
        if half is not None:  # the nearest hull point stops moving at ±half
            lo, hi = (-math.inf, -half) if v < -half else ((half, math.inf) if v > half else (-half, half))
        if len(ax) > 1:
            if v > ax[-1]:
                lo = max(lo, ax[-1])
            elif v < ax[0]:
                hi = min(hi, ax[0])
            else:
                i = int(np.clip(np.searchsorted(ax, v, side="left") - 1, 0, len(ax) - 2))
                lo, hi = max(lo, ax[i]), min(hi, ax[i + 1])
        lo, hi = lo - BOX_MARGIN_M, hi + BOX_MARGIN_M
        if len(ax) > 1:  # not more than the margin past the table's ends (nor above z_hold)
            top = ax[-1] if half is not None else max(ax[-1], m.z_hold)
            lo, hi = max(lo, ax[0] - BOX_MARGIN_M), min(hi, top + BOX_MARGIN_M)
        out += [lo, hi]
    return np.array(out)


def refresh_loads(model: SimModel, state: SimState, b: int, p: np.ndarray) -> bool:
    """Interpolate the loads and their gradient at p into simulation b's cache; False if p is outside the table.

    Trilinear in position: the ship's parts of the load (scattered, with the phase of the incident wave at the
    nearest hull point and e^{−ikd} put back; radiated, with e^{−ikd}), relative to the incident wave at p; the
    AUH-alone load linear in depth only (it is exact along the horizontal), and each component's depth decay f(z)
    put back (f(z)² on the mean drift). Above the table's top layer (to ``z_hold``) that layer is held. Sets xt, sd,
    dr at p, their gradients xg (x, y, z), sdg and drg (z), ref and cell (:func:`gradient_box`).
    """
    m = model
    p = np.array(p, dtype=float)
    if not _inside(m, p):
        return False
    zc = min(p[2], m.zs[-1])
    sx, wx = axis_weights(m.xs, p[0])
    sy, wy = axis_weights(m.ys, p[1])
    sz, wz = axis_weights(m.zs, zc)
    gx, gy = axis_slopes(m.xs, p[0]), axis_slopes(m.ys, p[1])
    gz = axis_slopes(m.zs, zc) * (p[2] <= m.zs[-1])
    c = slice(*state.active[b])
    k, cb, sb = m.k[c], m.cos_b[c], m.sin_b[c]
    hull = np.clip(p[:2], -m.hull, m.hull)  # the nearest point of the hull's waterplane box
    rel = p[:2] - hull
    dist = math.hypot(*rel)
    grad_d = rel / dist if dist > 0.0 else np.zeros(2)
    held = (rel != 0.0).astype(float)  # the nearest hull point does not move along that axis
    a_s = k * (rel[0] * cb + rel[1] * sb) - k * dist
    a_o = k * (p[0] * cb + p[1] * sb) - k * dist
    grad_as = k[:, None] * (held[None] * np.stack([cb, sb], axis=1) - grad_d[None])  # (nc, 2)
    grad_ao = k[:, None] * (np.stack([cb, sb], axis=1) - grad_d[None])
    scattered, outgoing = np.exp(1j * a_s), np.exp(1j * a_o)
    tables = m.env_s[sx, sy, sz][:, :, :, c], m.env_o[sx, sy, sz][:, :, :, c]
    decay = depth_decay(k, float(p[2]), m.depth)
    slope = depth_slope(k, float(p[2]), m.depth)  # f'/f
    # the envelopes and their derivatives along x, y, z: the trilinear weights' products with one factor differentiated
    weights = [(wx, wy, wz), (gx, wy, wz), (wx, gy, wz), (wx, wy, gz)]
    env = [[np.einsum("i,j,k,ijkcd->cd", *w, t) for w in weights] for t in tables]  # [scattered, outgoing][0, x, y, z]
    inc = np.einsum("k,kcd->cd", wz, m.env_inc[sz][:, c])
    inc_z = np.einsum("k,kcd->cd", gz, m.env_inc[sz][:, c])
    total = scattered[:, None] * env[0][0] + outgoing[:, None] * env[1][0] + inc
    grad = np.zeros(total.shape + (3,), dtype=complex)
    for a in range(2):
        grad[..., a] = (scattered[:, None] * (env[0][1 + a] + 1j * grad_as[:, a, None] * env[0][0])
                        + outgoing[:, None] * (env[1][1 + a] + 1j * grad_ao[:, a, None] * env[1][0]))
    grad[..., 2] = scattered[:, None] * env[0][3] + outgoing[:, None] * env[1][3] + inc_z + slope[:, None] * total
    state.xt[b] = 0.0
    state.xg[b] = 0.0
    state.xt[b, :, c] = (total * decay[:, None]).T
    state.xg[b, :, :, c] = (grad * decay[:, None, None]).transpose(2, 1, 0)
    state.sd[b, c] = np.sqrt(m.omega[c] * k * stokes_decay(k, float(p[2]), m.depth))
    state.sdg[b, c] = state.sd[b, c] * 0.5 * stokes_log_slope(k, float(p[2]), m.depth)
    if m.drift.shape[0]:
        state.dr[b, :, c] = (state.dre[b, c] * (decay**2)[:, None]).T
        state.drg[b, :, c] = 2.0 * slope[None, :] * state.dr[b, :, c]
    state.ref[b] = p
    if np.isnan(state.fol[b, 0]):  # the first: the loads' point then stays (it follows x_s with its play)
        state.fol[b] = p
    state.cell[b] = gradient_box(m, p)
    return True


def loads_along(state: SimState, b: int, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Simulation b's load per unit phasor (nc, 6), √(Stokes drift) (nc,) and mean drift (nc, 6) at p.

    Carried from its last refresh along the gradient: X(p) = X(ref) + ∇X · (p − ref).
    """
    dp = np.asarray(p, dtype=float) - state.ref[b]
    return ((state.xt[b] + np.tensordot(dp, state.xg[b], axes=1)).T, state.sd[b] + state.sdg[b] * dp[2],
            (state.dr[b] + state.drg[b] * dp[2]).T)


def refresh(model: SimModel, state: SimState, b: int, p: np.ndarray) -> bool:
    """Both refreshes at p (:func:`refresh_radiation`, then :func:`refresh_loads`); False if p is outside the table."""
    return refresh_radiation(model, state, b, p) and refresh_loads(model, state, b, p)


# ---------------------------------------------------------------------------------------------- actuators


def actuate(model: SimModel, act: np.ndarray, cmd: np.ndarray) -> np.ndarray:
    """Advance the actuator states ``act`` (10,) one step toward ``cmd`` (10,) in place; their body wrench (6,).

    Thrust and vectoring angle: clipped commands through first-order lags 1 − e^{−dt/τ}; engine volumes: the
    clipped rate integrated, then clipped. Thruster i pushes T_i (cos α_i d_i + sin α_i e_z) at r_i; engine i
    adds its volume's buoyancy, which :func:`rigid_rhs` turns with the attitude.
    """
    dt, lim = model.sim_dt, model.thr_lim
    act[:4] += -np.expm1(-dt / lim[:, 1]) * (np.clip(cmd[:4], -lim[:, 0], lim[:, 0]) - act[:4])
    act[4:8] += -np.expm1(-dt / lim[:, 3]) * (np.clip(cmd[4:8], -lim[:, 2], lim[:, 2]) - act[4:8])
    rate = np.clip(cmd[8:10], -model.eng_lim[:, 1], model.eng_lim[:, 1])
    act[8:10] = np.clip(act[8:10] + rate * dt, -model.eng_lim[:, 0], model.eng_lim[:, 0])
    alpha = act[4:8]
    force = act[:4, None] * (np.cos(alpha)[:, None] * model.thr_dir + np.sin(alpha)[:, None] * np.eye(3)[2])
    return np.concatenate([force.sum(axis=0), np.cross(model.thr_pos, force).sum(axis=0)])


# ---------------------------------------------------------------------------------------------- the equations


def rigid_rhs(model: SimModel, state: SimState, b: int, y: np.ndarray, held: dict[str, np.ndarray]) -> np.ndarray:
    """dy/dt (45,) of the rigid-body states y (45,) with the mid-step loads ``held``.

    ``held``: wave load "fw", memory force "frad" and mean drift load "fd" (ship axes, 6; the last has no moment
    about the body's own axis), Stokes drift "us" (ship axes, 3), thruster
    wrench "tau" (body, 6), engine volumes "vol" (2, m³). The slow layer in body axes (Kirchhoff form):

        (M_RB + A_b) ν̄̇ = −C_RB(ν̄)ν̄ − C_A(ν̄_r)ν̄_r − D_lin ν̄ − d(ν_w) − g(q̄) + τ,   A_b = Tᵀ A∞ T,

    the seakeeping layer in ship axes: (M_RB + A∞) ξ̈ = τ_wave − μ − D_lin ξ̇ − C ξ; the acceleration
    h = ω_h² ξ_L + 2ζ_h ω_h ξ̇_L of the free DOFs' low-pass leaves it for the slow layer; the reference's stages.
    """
    rot = rotation_matrix(y[3:7])
    v, w, nu = y[7:10], y[10:13], y[7:13]
    xi, xi_dot = y[13:19], y[19:25]
    mrb, lin, ainf, cur = state.mrb[b], state.lind[b], state.ainf[b], state.cur[b]
    rho_gv, weight, bg, rg = state.phys[b]
    t = heading_turn(rot)
    a_b = t.T @ ainf @ t
    v_r = v - rot.T @ cur
    p_rb = mrb @ nu
    p_a = a_b @ np.concatenate([v_r, w])
    coriolis = np.concatenate([np.cross(w, p_rb[:3] + p_a[:3]),
                               np.cross(w, p_rb[3:] + p_a[3:]) + np.cross(v, p_rb[:3]) + np.cross(v_r, p_a[:3])])
    # drag on the velocity relative to the water's slow motion (current, Stokes drift) and the wave rotation
    # (and the seakeeping layer's low-frequency translation ξ̇_L, y[HL + 4:HL + 7]: still the vehicle's own motion)
    nu_w = np.concatenate([v + rot.T @ (y[HL + 4:HL + 7] - cur - held["us"]), w + rot.T @ xi_dot[3:]])
    drag = state.quad[b] * np.abs(nu_w) * nu_w
    # weight at the CG, buoyancy ρgV at BG above it, the engines' ρgΔV at their bladders; e_z in body axes
    ez = rot.T @ np.array([0.0, 0.0, 1.0])
    lift = rg * held["vol"]
    restoring = np.concatenate([(rho_gv - weight + lift.sum()) * ez,
                                rho_gv * np.cross([0.0, 0.0, bg], ez)
                                + np.cross(model.eng_pos, lift[:, None] * ez[None]).sum(axis=0)])
    mean_drift = np.concatenate([rot.T @ held["fd"][:3], (rot.T @ held["fd"][3:]) * [1.0, 1.0, 0.0]])
    force = restoring + held["tau"] - drag - lin @ nu - coriolis + mean_drift
    stiff = np.diag([0.0, 0.0, 0.0, rho_gv * bg, rho_gv * bg, 0.0])
    wave = held["fw"] - held["frad"] - lin @ xi_dot - stiff @ xi
    # the seakeeping layer's free DOFs (translation, yaw) hand their low-frequency motion to the manoeuvring
    # layer: the same acceleration leaves one layer and enters the other (the total motion keeps it)
    k_h, c_h, w_s, w_l, _, w_h = model.transfer
    xi_l, xi_l_dot = y[HL:HL + 4], y[HL + 4:HL + 8]  # the low-pass of ξ's free DOFs (critically damped, ω_L)
    handed = np.zeros(6)
    handed[list(FREE)] = k_h * xi_l + c_h * xi_l_dot
    slow = np.linalg.solve(mrb + a_b, force) + np.concatenate([rot.T @ handed[:3], rot.T @ handed[3:]])
    # the seakeeping reference: f₁, f₂, f₃ = x_s, each a first-order low-pass (ω_s) of the one before, f₁ of
    # x̄_L + (3/ω_s) ẋ̄_L, x̄_L = x̄ + ξ_Q the low-frequency position
    f = y[XS_F:XS + 3].reshape(3, 3)
    xi_q = y[HL + 8:HL + 11]  # ξ_L's translation low-passed at ω_h: the offset not yet handed over
    xi_q_dot = w_h * (xi_l[:3] - xi_q)
    low = y[:3] + xi_q  # the vehicle's low-frequency position
    df = w_s * (np.stack([low + 3.0 / w_s * (rot @ v + xi_q_dot), f[0], f[1]]) - f)
    return np.concatenate([rot @ v, 0.5 * quat_mul(y[3:7], np.concatenate([[0.0], w])),
                           slow, xi_dot, np.linalg.solve(mrb + ainf, wave) - handed, df.ravel(),
                           xi_l_dot, w_l * w_l * (xi[list(FREE)] - xi_l) - 2.0 * w_l * xi_l_dot, xi_q_dot])


def wave_sums(phasor: np.ndarray, xt: np.ndarray, sd: np.ndarray, dr: np.ndarray, cos_b: np.ndarray,
              sin_b: np.ndarray, half_turn: np.ndarray, full_turn: np.ndarray, delta: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The step's mid-step wave sums, ship axes, and the phasors at its end.

    Wave load (6), Stokes drift (3) and mean drift load (6).
    ``phasor`` (nc,) complex at the step's start, ``xt`` (nc, 6) the load per unit phasor, ``sd`` (nc,) √(Stokes
    drift per m²), ``dr`` (nc, 6) mean drift load per m², ``delta`` (nc,) the phase change −k·Δx̄ along the slow
    path over the step. Newman's approximations: the slowly varying drift U_s = Re(W̄ V), W = Σ s_c P_c,
    V = Σ s_c (cos β_c, sin β_c) P_c; the slowly varying drift load F = Re(D P̄), D = Σ T_c P_c, P = Σ P_c.
    """
    h = 0.5 * delta
    mid = phasor * half_turn * (1.0 - 0.5 * h * h + 1j * h)
    load = (mid @ xt).real
    w_sum, vx, vy = sd @ mid, (sd * cos_b) @ mid, (sd * sin_b) @ mid
    drift = np.array([(np.conj(w_sum) * vx).real, (np.conj(w_sum) * vy).real, 0.0])
    mean_load = ((mid @ dr) * np.conj(mid.sum())).real
    end = phasor * full_turn * (1.0 - 0.5 * delta**2 + 1j * (delta - delta**3 / 6.0))
    return load, drift, mean_load, end


def total_pose(y: np.ndarray) -> np.ndarray:
    """The total motion (13,): x̄ + ξ_t, the quaternion of exp(S(ξ_r)) R̄, and R̄v̄ + ξ̇_t, R̄ω̄ + ξ̇_r (ship axes)."""
    a = y[16:19]
    th = float(np.linalg.norm(a))
    half = 0.5 if th < 1e-8 else math.sin(0.5 * th) / th
    dq = np.concatenate([[math.cos(0.5 * th)], half * a])
    rot = rotation_matrix(y[3:7])
    return np.concatenate([y[:3] + y[13:16], quat_mul(dq, y[3:7]), rot @ y[7:10] + y[19:22],
                           rot @ y[10:13] + y[22:25]])


# ---------------------------------------------------------------------------------------------- the step


def step(model: SimModel, state: SimState, b: int, cmd: np.ndarray, n_steps: int, rec_every: int = 0
         ) -> tuple[np.ndarray, np.ndarray]:
    """Advance simulation b of ``state`` (in place) ``n_steps`` steps with the command ``cmd`` (10,) held.

    As :func:`hydro.sim.kernel.advance_one` on one simulation. Returns the total pose (:func:`total_pose`) and the
    incident elevation at x̄ every ``rec_every`` steps (0: none), (n, 13) and (n,).
    """
    m, dt = model, model.sim_dt
    pg = propagators(m)
    lo, hi = (int(v) for v in state.active[b])
    c = slice(lo, hi)
    nj = len(m.sigma)
    y, act = state.y[b], state.act[b]
    cmd = np.asarray(cmd, dtype=float)
    phasor, theta = state.phasor[b, c].copy(), state.theta[b, c].copy()
    kx, ky, omega, amp = pg["kx"][c], pg["ky"][c], m.omega[c], state.amp[b, c]
    status, t, nstep = int(state.status[b]), float(state.t[b]), int(state.steps[b])
    poses, etas = [], []
    for i in range(n_steps):
        if status != STATUS_OK:
            break
        moved = float(np.sum((y[XS:XS + 3] - state.ref[b]) ** 2))
        box = state.cell[b]
        in_box = bool(np.all(box[0::2] <= y[XS:XS + 3]) and np.all(y[XS:XS + 3] <= box[1::2]))
        if not moved <= m.refresh_m**2 or not in_box:  # NaN ref: the first step
            moved_rad = float(np.sum((y[XS:XS + 3] - state.ref_rad[b]) ** 2))
            if not moved_rad <= m.radiation_refresh_m**2 and not refresh_radiation(m, state, b, y[XS:XS + 3]):
                status = STATUS_LEFT_TABLE
                break
            if not refresh_loads(m, state, b, y[XS:XS + 3]):
                status = STATUS_LEFT_TABLE
                break
        if not _inside(m, y[:3] + y[HL + 8:HL + 11], SLOW_MARGIN_M):  # the low-frequency position too, with its margin
            status = STATUS_LEFT_TABLE
            break
        tau = actuate(m, act, cmd)
        dx = dt * m.transfer[TR_WS] * (y[XS - 3:XS] - y[XS:XS + 3])  # x_s's predicted move: the phasors follow it
        gap = y[XS:XS + 3] - state.fol[b]  # the loads' point follows x_s with follow_m of play, in steps
        if np.linalg.norm(gap) > m.follow_m + m.follow_step_m:
            state.fol[b] += (1.0 - m.follow_m / np.linalg.norm(gap)) * gap
        xt, sd, dr = loads_along(state, b, state.fol[b])
        fw, us, fd, phasor = wave_sums(phasor, xt[c], sd[c], dr[c], m.cos_b[c], m.sin_b[c], pg["half_turn"][c],
                                       pg["full_turn"][c], -(kx * dx[0] + ky * dx[1]))
        # RK4 with the memory force at its stages' times: of z = x_c + i x_s at the start, then propagated exactly to
        # the middle for ξ̇ linear at ξ̈₀ (k1's), extrapolated linearly from the two to the end; the wave load at
        # mid-step
        xi_dot0 = y[19:25].copy()
        z = (y[RAD0:RAD0 + 6 * nj] + 1j * y[RAD0 + 6 * nj:RAD0 + 12 * nj]).reshape(nj, 6)

        def memory(zz: np.ndarray) -> np.ndarray:
            return state.cr[b] @ (zz.real - pg["ratio"][:, None] * zz.imag).ravel()

        held = {"fw": fw, "frad": memory(z), "us": us, "fd": fd, "tau": tau, "vol": act[8:10].copy()}
        y0 = y[:N_RIGID].copy()
        k1 = rigid_rhs(m, state, b, y0, held)
        acc0 = k1[19:25]
        zm = pg["eh"][:, None] * z + pg["gh"][:, None] * xi_dot0[None] + pg["hh"][:, None] * acc0[None]
        mid = {**held, "frad": memory(zm)}
        k2 = rigid_rhs(m, state, b, y0 + 0.5 * dt * k1, mid)
        k3 = rigid_rhs(m, state, b, y0 + 0.5 * dt * k2, mid)
        k4 = rigid_rhs(m, state, b, y0 + dt * k3, {**held, "frad": 2.0 * mid["frad"] - held["frad"]})
        y[:N_RIGID] = y0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        ok = bool(np.all(np.isfinite(y[:N_RIGID])))
        # the memory over the step, exact for ξ̇ linear between the step's ends
        slope = (y[19:25] - xi_dot0) / dt
        z = pg["e"][:, None] * z + pg["g"][:, None] * xi_dot0[None] + pg["h"][:, None] * slope[None]
        y[RAD0:RAD0 + 6 * nj] = z.real.ravel()
        y[RAD0 + 6 * nj:RAD0 + 12 * nj] = z.imag.ravel()
        y[3:7] /= np.linalg.norm(y[3:7])
        if not ok:
            status = STATUS_NONFINITE
            break
        # the reference kept within r_s of x̄: its stages moved back together, the phasors with them
        gap = y[XS:XS + 3] - y[:3] - y[HL + 8:HL + 11]
        r_s = m.transfer[TR_RS]
        if np.linalg.norm(gap) > r_s:
            back = (1.0 - r_s / np.linalg.norm(gap)) * gap
            for k in range(3):
                y[XS_F + 3 * k:XS_F + 3 * k + 3] -= back
            phasor = phasor * np.exp(1j * (kx * back[0] + ky * back[1]))
        # the exact phases: ω dt in time, −k·Δx_s along x_s's actual move; the phasors reset to them now and then
        theta += omega * dt - (kx * (y[XS] - y0[XS]) + ky * (y[XS + 1] - y0[XS + 1]))
        if (nstep + 1) % RESYNC_STEPS == 0:
            phasor = amp * np.exp(1j * theta)
        nstep += 1
        t += dt
        if rec_every > 0 and (i + 1) % rec_every == 0:
            poses.append(total_pose(y))
            etas.append(phasor.real.sum())
    state.status[b], state.t[b], state.steps[b] = status, t, nstep
    state.phasor[b, c], state.theta[b, c] = phasor, theta
    return np.reshape(poses, (-1, N_POSE)), np.asarray(etas, dtype=float)
