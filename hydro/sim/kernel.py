"""The numba kernel of the two-layer model (:mod:`hydro.sim.model` assembles its arrays; equations in docs/physics.md).

State of one simulation, ``y``:

======  =====================================================================================
0:3     slow CG position x̄ (ship frame, m)
3:7     slow attitude q̄ (unit quaternion w, x, y, z; body → ship axes)
7:13    slow body velocity ν̄ = (u, v, w, p, q, r) (body axes)
13:19   wave-frequency motion ξ (ship axes at x_s: three displacements, m, three small rotations, rad)
19:25   its velocity ξ̇
25:34   the seakeeping reference's filter stages f₁, f₂, f₃ = x_s (:data:`XS_F`, :data:`XS`; ship frame, m)
34:42   the hand-over low-pass ξ_L of ξ's free DOFs (surge, sway, heave, yaw) and its rate (:data:`HL`)
42:45   ξ_Q, ξ_L's translation low-passed once more (at ω_h): the offset the reference adds to x̄
45:     radiation states: x_c of pole j, DOF e at 45 + 6j + e; x_s at 45 + 6J + 6j + e
======  =====================================================================================

Manoeuvring layer (body axes, about the CG, Kirchhoff form with M = M_RB + A∞_b)::

    M ν̄̇ = −C_RB(ν̄)ν̄ − C_A(ν̄_r)ν̄_r − D_lin ν̄ − d(ν_w) − g(q̄) + τ_thr + τ_eng (+ M R̄ᵀ h),   ẋ̄ = R̄ v̄,
    q̄̇ = ½ q̄ ⊗ (0, ω̄)

with ν̄_r = ν̄ − (R̄ᵀ v_c, 0) and A∞_b the upright data turned by the heading ψ̄ only (a body of revolution's
body-fixed added mass; near the hull the upright data at its heading). d is the quadratic drag on the velocity
relative to the water ν_w: the slow velocity against the current and the waves' slowly varying Stokes drift at x_s
(Newman's approximation, :data:`hydro.sim.forcing.N_WAVE`), plus the wave-frequency rotation.

Seakeeping layer (ship axes, at the seakeeping reference x_s), linear::

    (M_RB + A∞) ξ̈ + μ + D_lin ξ̇ + C ξ = τ_wave(x_s, t) (− M h),   μ = Σ_j C_j (x_c,j − (σ_j/ω_j) x_s,j),
    ż_j = λ_j z_j + ξ̇

x_s is the vehicle's low-frequency position x̄ + ξ_Q without its wave-frequency part (a controller's wave-frequency
thrust moves x̄ too): f₁ a first-order low-pass (ω_s) of x̄ + ξ_Q + (3/ω_s)(ẋ̄ + ξ̇_Q), f₂ of f₁, x_s = f₃ of f₂;
x_s = x̄ at constant velocity, held within r_s of x̄ + ξ_Q. Loads, phases and
coefficients follow x_s, so the linear layer is driven by linear loads only: taken along x̄'s wave-frequency
motion, their products would be low-frequency loads in a layer that has neither restoring nor low-frequency
damping in surge, sway, heave and yaw. Whatever low-frequency motion those free DOFs still take is handed to the
manoeuvring layer: the acceleration h = ω_h² ξ_L + 2ζ_h ω_h ξ̇_L of ξ's critically damped low-pass ξ_L (corner
ω_L) leaves the seakeeping layer and enters the manoeuvring one, so the total motion keeps it.

The total motion (what sensors see) is x = x̄ + ξ_lin, R = exp(S(ξ_rot)) R̄ (:func:`total_pose`).

Integration: RK4 over the 45 rigid-body states per step with the wave load and the memory force at its stages'
times (start, middle, end; phasors advanced by recurrence along x_s's path, re-synchronised exactly every
``RESYNC_STEPS``; the radiation states propagated exactly from the start for ξ̇ linear at the first stage's ξ̈)
and the Stokes drift and mean drift load at mid-step, then the radiation states advanced exactly over the step for
ξ̇ linear between its ends. :func:`advance` is batched and parallel over simulations.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from hydro.sim.actuators import actuate
from hydro.sim.forcing import DRIFT, N_WAVE, memory_force, wave_pass  # noqa: F401  (re-exported)
from hydro.sim.jit import FASTMATH, hot  # noqa: F401  (FASTMATH re-exported)
from hydro.sim.lookup import follow, inside, refresh_loads, refresh_radiation

RESYNC_STEPS = 500
"""Steps between exact re-synchronisations of the wave phasors."""
N_RIGID = 45
"""Rigid-body states: slow position 3, quaternion 4, slow velocity 6, wave-frequency motion 6 and velocity 6, the
seakeeping reference's three filter stages 3 × 3 (the last is x_s), the hand-over filter's 4 + 4, and ξ_Q (3)."""
XS_F = 25
"""First of the seakeeping reference's filter stages f₁, f₂, f₃ = x_s (3 each, ship frame, m)."""
XS = XS_F + 6
"""The seakeeping reference x_s."""
HL = XS + 3
"""The hand-over low-pass ξ_L of the free DOFs (4), then its rate (4), then ξ_Q (3): ξ_L's translation through a
first-order low-pass at ω_h, the seakeeping layer's offset that the reference adds to x̄."""
FREE = (0, 1, 2, 5)
"""The seakeeping layer's DOFs without restoring (surge, sway, heave, yaw), whose low-frequency motion is handed on."""
RAD0 = N_RIGID
"""Index of the first radiation state."""
N_COMMANDS = 10
"""Command vector: thrust (4, N), vectoring angle (4, rad), buoyancy-engine volume rate (2, m³/s)."""
N_POSE = 13
"""Total pose record: position (3, ship frame), quaternion (4), velocity in ship axes (6)."""
STATUS_OK, STATUS_LEFT_TABLE, STATUS_NONFINITE = 0, 1, 2
STATUS_TEXT = {STATUS_OK: "ok", STATUS_LEFT_TABLE: "left the coefficient table", STATUS_NONFINITE: "non-finite state"}

TR_K, TR_C, TR_WS, TR_WL, TR_RS, TR_WH = range(6)
"""Places in ``SimModel.transfer``: ω_h², 2ζ_h ω_h, ω_s, ω_L, r_s, ω_h (the layers' coupling,
:mod:`hydro.sim.config`)."""

SLOW_MARGIN_M = 0.1
"""How far (m) the slow position x̄ may run past the table's edges (the coefficients are taken at x_s) before the
simulation stops as having left the table."""

N_CHUNKS = 64
"""A batch is stepped in at most this many chunks of simulations, each with its own work arrays."""


@hot(fastmath=True)
def rotation(y, i, r):
    """Rotation matrix (body → ship axes) of the unit quaternion y[i:i+4] into r (3, 3)."""
    w, x, yy, z = y[i], y[i + 1], y[i + 2], y[i + 3]
    r[0, 0] = 1 - 2 * (yy * yy + z * z)
    r[0, 1] = 2 * (x * yy - w * z)
    r[0, 2] = 2 * (x * z + w * yy)
    r[1, 0] = 2 * (x * yy + w * z)
    r[1, 1] = 1 - 2 * (x * x + z * z)
    r[1, 2] = 2 * (yy * z - w * x)
    r[2, 0] = 2 * (x * z - w * yy)
    r[2, 1] = 2 * (yy * z + w * x)
    r[2, 2] = 1 - 2 * (x * x + yy * yy)


@hot(fastmath=True)
def _rhs(s, b, minv, ainf, frad, fw, uw, fd, tau, vol, eng_pos, s_transfer, y, dy, r, wk):
    """dy/dt of the 45 rigid-body states.

    The wave load fw, water velocity uw, mean drift load fd (ship axes), memory force frad (ship axes) and thruster
    wrench tau (body axes) are held; ``wk`` (24,): work array. Runs four times per step.
    """
    rotation(y, 3, r)
    u, v, w, p, q, rr = y[7], y[8], y[9], y[10], y[11], y[12]
    dy[0] = r[0, 0] * u + r[0, 1] * v + r[0, 2] * w
    dy[1] = r[1, 0] * u + r[1, 1] * v + r[1, 2] * w
    dy[2] = r[2, 0] * u + r[2, 1] * v + r[2, 2] * w
    qw, qx, qy, qz = y[3], y[4], y[5], y[6]  # q̇ = ½ q ⊗ (0, ω_b)
    dy[3] = -0.5 * (qx * p + qy * q + qz * rr)
    dy[4] = 0.5 * (qw * p + qy * rr - qz * q)
    dy[5] = 0.5 * (qw * q + qz * p - qx * rr)
    dy[6] = 0.5 * (qw * rr + qx * q - qy * p)
    # the heading ψ̄ of the body's x axis: the upright data's axes for the added mass of the slow layer
    ch, sh = r[0, 0], r[1, 0]
    nh = math.sqrt(ch * ch + sh * sh)
    if nh > 1e-9:
        ch, sh = ch / nh, sh / nh
    else:
        ch, sh = 1.0, 0.0
    cur, mrb = s.cur[b], s.mrb[b]
    vc0 = r[0, 0] * cur[0] + r[1, 0] * cur[1] + r[2, 0] * cur[2]  # current, body axes
    vc1 = r[0, 1] * cur[0] + r[1, 1] * cur[1] + r[2, 1] * cur[2]
    vc2 = r[0, 2] * cur[0] + r[1, 2] * cur[1] + r[2, 2] * cur[2]
    ur0, ur1, ur2 = u - vc0, v - vc1, w - vc2
    # velocity relative to the water for the drag: the slow velocity against the current and the waves' slowly
    # varying Stokes drift (uw), and the wave-frequency rotation; the wave-frequency translation relative to the
    # local water (the incident and the ship's waves) is second order for a body that follows it, as the AUH does
    # (and the seakeeping layer's low-frequency translation ξ̇_L: the hand-over's share, still the vehicle's motion)
    xd0, xd1, xd2 = y[HL + 4] - uw[0] - cur[0], y[HL + 5] - uw[1] - cur[1], y[HL + 6] - uw[2] - cur[2]
    uw0 = u + r[0, 0] * xd0 + r[1, 0] * xd1 + r[2, 0] * xd2
    uw1 = v + r[0, 1] * xd0 + r[1, 1] * xd1 + r[2, 1] * xd2
    uw2 = w + r[0, 2] * xd0 + r[1, 2] * xd1 + r[2, 2] * xd2
    ww0 = p + r[0, 0] * y[22] + r[1, 0] * y[23] + r[2, 0] * y[24]
    ww1 = q + r[0, 1] * y[22] + r[1, 1] * y[23] + r[2, 1] * y[24]
    ww2 = rr + r[0, 2] * y[22] + r[1, 2] * y[23] + r[2, 2] * y[24]
    # restoring (weight at the CG, buoyancy BG above it) and the buoyancy engines, body axes
    ph = s.phys[b]
    rho_gv, weight, bg, rg = ph[0], ph[1], ph[2], ph[3]
    ez0, ez1, ez2 = r[2, 0], r[2, 1], r[2, 2]  # Rᵀ e_z
    net = rho_gv - weight
    f3 = -bg * rho_gv * ez1
    f4 = bg * rho_gv * ez0
    f5 = 0.0
    for i in range(eng_pos.shape[0]):
        fb = rg * vol[i]
        net += fb
        px, py, pz = eng_pos[i, 0], eng_pos[i, 1], eng_pos[i, 2]
        f3 += fb * (py * ez2 - pz * ez1)
        f4 += fb * (pz * ez0 - px * ez2)
        f5 += fb * (px * ez1 - py * ez0)
    qd = s.quad[b]
    f0 = net * ez0 - qd[0] * abs(uw0) * uw0 + tau[0]
    f1 = net * ez1 - qd[1] * abs(uw1) * uw1 + tau[1]
    f2 = net * ez2 - qd[2] * abs(uw2) * uw2 + tau[2]
    f3 += tau[3] - qd[3] * abs(ww0) * ww0
    f4 += tau[4] - qd[4] * abs(ww1) * ww1
    f5 += tau[5] - qd[5] * abs(ww2) * ww2
    # the mean drift load (ship axes) into body axes; none about the body's own axis (a body of revolution)
    f0 += r[0, 0] * fd[0] + r[1, 0] * fd[1] + r[2, 0] * fd[2]
    f1 += r[0, 1] * fd[0] + r[1, 1] * fd[1] + r[2, 1] * fd[2]
    f2 += r[0, 2] * fd[0] + r[1, 2] * fd[1] + r[2, 2] * fd[2]
    f3 += r[0, 0] * fd[3] + r[1, 0] * fd[4] + r[2, 0] * fd[5]
    f4 += r[0, 1] * fd[3] + r[1, 1] * fd[4] + r[2, 1] * fd[5]
    ld = s.lind[b]
    nu = (u, v, w, p, q, rr)
    fl, pr, pa, acc6 = wk[0:6], wk[6:12], wk[12:18], wk[18:24]
    for d in range(6):
        acc = 0.0
        for e in range(6):
            acc += ld[d, e] * nu[e]
        fl[d] = acc
    # Kirchhoff: impulses of the rigid body (ν̄) and of the added mass (ν̄_r, turned to the heading axes and back)
    for d in range(6):
        acc = 0.0
        for e in range(6):
            acc += mrb[d, e] * nu[e]
        pr[d] = acc
    t0, t1 = ch * ur0 - sh * ur1, sh * ur0 + ch * ur1
    t3, t4 = ch * p - sh * q, sh * p + ch * q
    tv = (t0, t1, ur2, t3, t4, rr)
    for d in range(6):
        acc = 0.0
        for e in range(6):
            acc += ainf[d, e] * tv[e]
        pa[d] = acc
    a0, a1 = ch * pa[0] + sh * pa[1], -sh * pa[0] + ch * pa[1]
    a3, a4 = ch * pa[3] + sh * pa[4], -sh * pa[3] + ch * pa[4]
    a2, a5 = pa[2], pa[5]
    l0, l1, l2 = pr[0] + a0, pr[1] + a1, pr[2] + a2
    h0, h1, h2 = pr[3] + a3, pr[4] + a4, pr[5] + a5
    f0 += -(q * l2 - rr * l1) - fl[0]
    f1 += -(rr * l0 - p * l2) - fl[1]
    f2 += -(p * l1 - q * l0) - fl[2]
    f3 += -(q * h2 - rr * h1) - (v * pr[2] - w * pr[1]) - (ur1 * a2 - ur2 * a1) - fl[3]
    f4 += -(rr * h0 - p * h2) - (w * pr[0] - u * pr[2]) - (ur2 * a0 - ur0 * a2) - fl[4]
    f5 += -(p * h1 - q * h0) - (u * pr[1] - v * pr[0]) - (ur0 * a1 - ur1 * a0) - fl[5]
    # ν̄̇ = Tᵀ (M_RB + A∞)⁻¹ T f_b, T the heading rotation
    g = (ch * f0 - sh * f1, sh * f0 + ch * f1, f2, ch * f3 - sh * f4, sh * f3 + ch * f4, f5)
    for d in range(6):
        acc = 0.0
        for e in range(6):
            acc += minv[d, e] * g[e]
        acc6[d] = acc
    dy[7] = ch * acc6[0] + sh * acc6[1]
    dy[8] = -sh * acc6[0] + ch * acc6[1]
    dy[9] = acc6[2]
    dy[10] = ch * acc6[3] + sh * acc6[4]
    dy[11] = -sh * acc6[3] + ch * acc6[4]
    dy[12] = acc6[5]
    # seakeeping layer, ship axes: (M_RB + A∞) ξ̈ = τ_wave − μ − D_lin ξ̇ − C ξ
    k55 = rho_gv * bg
    for d in range(6):
        dy[13 + d] = y[19 + d]
    for d in range(6):
        acc = fw[d] - frad[d]
        for e in range(6):
            acc -= ld[d, e] * y[19 + e]
        if d == 3 or d == 4:
            acc -= k55 * y[13 + d]
        acc6[d] = acc
    for d in range(6):
        acc = 0.0
        for e in range(6):
            acc += minv[d, e] * acc6[e]
        dy[19 + d] = acc
    # the free DOFs (translation, yaw) hand their low-frequency motion to the slow layer: the acceleration
    # h = ω_h² ξ_L + 2ζ_h ω_h ξ̇_L of ξ's low-pass ξ_L (critically damped, ω_L) leaves the seakeeping layer and
    # enters the manoeuvring one (body axes)
    k_h, c_h, w_l = s_transfer[TR_K], s_transfer[TR_C], s_transfer[TR_WL]
    for i in range(4):
        dy[HL + i] = y[HL + 4 + i]
        dy[HL + 4 + i] = w_l * w_l * (y[13 + FREE[i]] - y[HL + i]) - 2.0 * w_l * y[HL + 4 + i]
    h0 = k_h * y[HL] + c_h * y[HL + 4]
    h1 = k_h * y[HL + 1] + c_h * y[HL + 5]
    h2 = k_h * y[HL + 2] + c_h * y[HL + 6]
    h5 = k_h * y[HL + 3] + c_h * y[HL + 7]
    dy[19] -= h0
    dy[20] -= h1
    dy[21] -= h2
    dy[24] -= h5
    dy[7] += r[0, 0] * h0 + r[1, 0] * h1 + r[2, 0] * h2
    dy[8] += r[0, 1] * h0 + r[1, 1] * h1 + r[2, 1] * h2
    dy[9] += r[0, 2] * h0 + r[1, 2] * h1 + r[2, 2] * h2
    dy[10] += r[2, 0] * h5
    dy[11] += r[2, 1] * h5
    dy[12] += r[2, 2] * h5
    # the seakeeping reference x_s: three first-order low-passes (ω_s) of x̄ + (3/ω_s) ẋ̄, exact for x̄ at
    # constant velocity, (1 + 3s/ω_s)/(1 + s/ω_s)³ of x̄'s wave-frequency motion
    wf = s_transfer[TR_WS]
    # of the vehicle's low-frequency position x̄ + ξ_Q: the offset the seakeeping layer has not yet handed over is
    # where the vehicle is too (ξ_Q: ξ_L once more low-passed, at ω_h, so that no wave-frequency motion gets in)
    w_h = s_transfer[TR_WH]
    for d in range(3):
        dy[HL + 8 + d] = w_h * (y[HL + d] - y[HL + 8 + d])
        dy[XS_F + d] = wf * (y[d] + y[HL + 8 + d] - y[XS_F + d]) + 3.0 * (dy[d] + dy[HL + 8 + d])
    for d in range(3, 9):
        dy[XS_F + d] = wf * (y[XS_F + d - 3] - y[XS_F + d])


@hot(fastmath=True)
def total_pose(y, out):
    """The total motion, slow ⊕ wave-frequency, into out (13).

    Position (3, ship frame), quaternion (4, body → ship), velocity (6, ship axes: linear, angular).
    """
    for d in range(3):
        out[d] = y[d] + y[13 + d]
    a0, a1, a2 = y[16], y[17], y[18]
    th = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    cw = math.cos(0.5 * th)
    sf = 0.5 if th < 1e-8 else math.sin(0.5 * th) / th  # sin(θ/2)/θ → 1/2
    dw, dx, dy, dz = cw, sf * a0, sf * a1, sf * a2
    qw, qx, qy, qz = y[3], y[4], y[5], y[6]  # δq ⊗ q̄
    out[3] = dw * qw - dx * qx - dy * qy - dz * qz
    out[4] = dw * qx + qw * dx + (dy * qz - dz * qy)
    out[5] = dw * qy + qw * dy + (dz * qx - dx * qz)
    out[6] = dw * qz + qw * dz + (dx * qy - dy * qx)
    w, x, yy, z = qw, qx, qy, qz
    r00, r01, r02 = 1 - 2 * (yy * yy + z * z), 2 * (x * yy - w * z), 2 * (x * z + w * yy)
    r10, r11, r12 = 2 * (x * yy + w * z), 1 - 2 * (x * x + z * z), 2 * (yy * z - w * x)
    r20, r21, r22 = 2 * (x * z - w * yy), 2 * (yy * z + w * x), 1 - 2 * (x * x + yy * yy)
    for k, o in ((7, 19), (10, 22)):
        b0, b1, b2 = y[k], y[k + 1], y[k + 2]
        out[k] = r00 * b0 + r01 * b1 + r02 * b2 + y[o]
        out[k + 1] = r10 * b0 + r11 * b1 + r12 * b2 + y[o + 1]
        out[k + 2] = r20 * b0 + r21 * b1 + r22 * b2 + y[o + 2]


N_WORK_SCALARS = 24
"""Scalars of the per-thread work array besides the RK4 stages and the radiation sums."""


@njit(cache=True)
def work_arrays(m):
    """The work arrays of :func:`advance_one`, one set per thread, reused for every simulation it steps.

    Made once per batch chunk: a per-call allocation, or a raising operation in the kernel, would stop numba
    pruning the reference counts of every array of ``m`` and ``s`` at each call.
    """
    nc = m.omega.shape[0]
    n6 = 6 * m.sigma.shape[0]
    ws = np.empty(5 * N_RIGID + N_WAVE + 3 + 6 + 10 + 6 * nc + 6 + 6 + n6 + 18 + 8 + 24 + 3 + 3 + 6 + N_WORK_SCALARS)
    return (ws, np.empty((7, 3)), np.empty((3, 6, nc)), np.empty((2, nc), dtype=np.complex128), np.empty((6, 12)),
            np.empty((8, 12 * nc)))


@njit(cache=True, error_model="numpy", inline="always")
def _take(ws, at, n):
    """The view ws[at:at + n] and the next offset (the work array carved without allocating).

    A counting function (it returns an array), inlined, so compiled with its caller's options: a function compiled
    without reference counting must not hand an array to a caller that counts (:mod:`hydro.sim.jit`).
    """
    return ws[at:at + n], at + n


@hot(fastmath=True, inline="always")
def advance_one(m, s, b, cmd, n_steps, rec_every, rec, eta, rec_start, wk):
    """Advance simulation b ``n_steps`` steps with ``cmd`` (10,) held; ``wk``: work arrays of :func:`work_arrays`.

    Every ``rec_every`` steps (0: never) the total pose (:func:`total_pose`) goes to ``rec[b, i]`` and the incident
    elevation at x̄ to ``eta[b, i]``, i counted from ``rec_start``.
    """
    ws, wr, wx, wc, wi, wa = wk
    dt = m.sim_dt
    c0 = s.active[b, 0]
    nc = s.active[b, 1] - c0  # the active components c0 … c0 + nc − 1 (local index c ↔ component c0 + c)
    y = s.y[b]
    k1, at = _take(ws, 0, N_RIGID)
    k2, at = _take(ws, at, N_RIGID)
    k3, at = _take(ws, at, N_RIGID)
    k4, at = _take(ws, at, N_RIGID)
    tmp, at = _take(ws, at, N_RIGID)
    r = wr[0:3]
    sums, at = _take(ws, at, N_WAVE)
    uw, at = _take(ws, at, 3)
    tau, at = _take(ws, at, 6)
    fw = sums[0:6]
    act, at = _take(ws, at, 10)
    for d in range(10):
        act[d] = s.act[b, d]
    t = s.t[b]
    nstep = s.steps[b]
    theta, at = _take(ws, at, nc)
    for c in range(nc):
        theta[c] = s.theta[b, c0 + c]
    omega, amp = m.omega[c0:c0 + nc], s.amp[b, c0:c0 + nc]
    pr, at = _take(ws, at, nc)
    pi, at = _take(ws, at, nc)
    for c in range(nc):
        pr[c], pi[c] = s.phasor[b, c0 + c].real, s.phasor[b, c0 + c].imag
    sw = m.step_waves
    c1 = c0 + nc
    hr, hi, fr, fi = sw[0, c0:c1], sw[1, c0:c1], sw[2, c0:c1], sw[3, c0:c1]
    kx, ky = sw[4, c0:c1], sw[5, c0:c1]
    xr, xi, dr = wx[0], wx[1], wx[2]
    has_drift = m.drift.shape[0] > 0
    nj = m.sigma.shape[0]
    n6 = 6 * nj
    sq = m.step_poles
    eh_r, eh_i, gh_r, gh_i = sq[0], sq[1], sq[2], sq[3]
    e_r, e_i, g_r, g_i, h_r, h_i, ratio = sq[4], sq[5], sq[6], sq[7], sq[8], sq[9], sq[10]
    hh_r, hh_i, one, zero = sq[11], sq[12], sq[13], sq[14]
    nun, at = _take(ws, at, 6)
    frad, at = _take(ws, at, 6)
    xmid, at = _take(ws, at, n6)
    acc0, at = _take(ws, at, 6)
    fr0, at = _take(ws, at, 6)
    fr1, at = _take(ws, at, 6)
    sd, at = _take(ws, at, nc)
    mr, at = _take(ws, at, nc)
    mi, at = _take(ws, at, nc)
    cb, sb = m.cos_b[c0:c1], m.sin_b[c0:c1]
    lag, at = _take(ws, at, 8)
    wrk, at = _take(ws, at, 24)
    dpb, at = _take(ws, at, 3)
    lowp, at = _take(ws, at, 3)
    fd, at = _take(ws, at, 6)
    for d in range(6):
        fd[d] = 0.0
    trig = wr[3:7]
    for i in range(4):
        lag[i] = 1.0 - math.exp(-dt / m.thr_lim[i, 1])
        lag[4 + i] = 1.0 - math.exp(-dt / m.thr_lim[i, 3])
        trig[i, 0], trig[i, 1], trig[i, 2] = act[4 + i], math.cos(act[4 + i]), math.sin(act[4 + i])
    status = s.status[b]
    vol = act[8:10]
    minv, ainf, cr = s.minv[b], s.ainf[b], s.cr[b]
    stale = True  # the wave pass's load arrays (this thread's) do not hold this simulation's loads yet
    for step in range(n_steps):
        if status != STATUS_OK:
            break
        moved = 0.0
        for d in range(3):
            moved += (y[XS + d] - s.ref[b, d]) ** 2
        box = s.cell[b]
        if not moved <= m.refresh_m ** 2 or not (box[0] <= y[XS] <= box[1] and box[2] <= y[XS + 1] <= box[3]
                                                    and box[4] <= y[XS + 2] <= box[5]):  # NaN ref: first step
            moved = 0.0  # A∞, the memory and the mean drift: every radiation_refresh_m (they vary over metres)
            for d in range(3):
                moved += (y[XS + d] - s.ref_rad[b, d]) ** 2
            if not moved <= m.radiation_refresh_m ** 2:
                if not refresh_radiation(m, s, b, y[XS:XS + 3], wi):
                    status = STATUS_LEFT_TABLE
                    break
            if not refresh_loads(m, s, b, y[XS:XS + 3], wc, wa):
                status = STATUS_LEFT_TABLE
                break
            stale = True
        for d in range(3):  # the vehicle's low-frequency position too (x_s lags it when it accelerates)
            lowp[d] = y[d] + y[HL + 8 + d]
        if not inside(m, lowp, SLOW_MARGIN_M):
            status = STATUS_LEFT_TABLE
            break
        actuate(m, act, cmd, dt, lag, trig, tau)
        # the seakeeping reference's predicted move over the step (the phasors follow x_s)
        wf = m.transfer[TR_WS]
        for d in range(3):
            dpb[d] = dt * wf * (y[XS - 3 + d] - y[XS + d])
        # the loads carried along their gradient from the last refresh to a point that follows x_s with follow_m of
        # play, in steps of follow_step_m: they change with it in small steps (each jump kicks the seakeeping
        # layer's free translation), but not with the trace of wave-frequency motion x_s keeps (that would put a
        # mean on the linear layer's loads)
        fol = s.fol[b]
        g0, g1, g2 = y[XS] - fol[0], y[XS + 1] - fol[1], y[XS + 2] - fol[2]
        gap = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        if gap > m.follow_m + m.follow_step_m:
            sc = 1.0 - m.follow_m / gap
            fol[0] += sc * g0
            fol[1] += sc * g1
            fol[2] += sc * g2
            stale = True
        if stale:
            follow(s, b, fol[0] - s.ref[b, 0], fol[1] - s.ref[b, 1], fol[2] - s.ref[b, 2], xr, xi, dr, sd, c0, nc)
            stale = False
        resync = (nstep + 1) % RESYNC_STEPS == 0
        wave_pass(xr, xi, sd, dr, has_drift, cb, sb, pr, pi, hr, hi, fr, fi, kx, ky, dpb[0], dpb[1], mr, mi, sums)
        if has_drift:  # the ship's share of the slowly varying mean drift load (ship axes, Newman's approximation)
            for d in range(6):
                fd[d] = sums[DRIFT + 2 * d] * sums[DRIFT + 12] + sums[DRIFT + 2 * d + 1] * sums[DRIFT + 13]
        # the slowly varying Stokes drift at x̄ (Newman's approximation of the difference-frequency terms): the
        # water's mean velocity that a body following the waves drifts with
        uw[0] = sums[6] * sums[8] + sums[7] * sums[9]
        uw[1] = sums[6] * sums[10] + sums[7] * sums[11]
        uw[2] = 0.0
        # RK4 with the memory force at its stages' times: of the states at the step's start (the first stage), then
        # propagated exactly to its middle for ξ̇ linear at the first stage's ξ̈₀ (the second and third), and
        # extrapolated linearly from the two to its end (the last); the wave load held at its mid-step value
        for d in range(6):
            nun[d] = y[19 + d]
            acc0[d] = 0.0
        memory_force(y, RAD0, nj, one, zero, zero, zero, zero, zero, ratio, nun, acc0, cr, xmid, fr0)
        _rhs(s, b, minv, ainf, fr0, fw, uw, fd, tau, vol, m.eng_pos, m.transfer, y, k1, r, wrk)
        for d in range(6):
            acc0[d] = k1[19 + d]
        memory_force(y, RAD0, nj, eh_r, eh_i, gh_r, gh_i, hh_r, hh_i, ratio, nun, acc0, cr, xmid, frad)
        for d in range(6):
            fr1[d] = 2.0 * frad[d] - fr0[d]
        for j in range(N_RIGID):
            tmp[j] = y[j] + 0.5 * dt * k1[j]
        _rhs(s, b, minv, ainf, frad, fw, uw, fd, tau, vol, m.eng_pos, m.transfer, tmp, k2, r, wrk)
        for j in range(N_RIGID):
            tmp[j] = y[j] + 0.5 * dt * k2[j]
        _rhs(s, b, minv, ainf, frad, fw, uw, fd, tau, vol, m.eng_pos, m.transfer, tmp, k3, r, wrk)
        for j in range(N_RIGID):
            tmp[j] = y[j] + dt * k3[j]
        _rhs(s, b, minv, ainf, fr1, fw, uw, fd, tau, vol, m.eng_pos, m.transfer, tmp, k4, r, wrk)
        ok = True
        x0, x1 = y[XS], y[XS + 1]
        for j in range(N_RIGID):
            y[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            if not math.isfinite(y[j]):
                ok = False
        # radiation states over the step, exactly for ξ̇ linear between the step's ends:
        # z ← E z + G ξ̇_n + H (ξ̇_{n+1} − ξ̇_n)/dt, z = x_c + i x_s, E = e^{λ dt}
        for j in range(nj):
            for e in range(6):
                ic = RAD0 + 6 * j + e
                zr, zi = y[ic], y[ic + n6]
                sl = (y[19 + e] - nun[e]) / dt
                y[ic] = e_r[j] * zr - e_i[j] * zi + g_r[j] * nun[e] + h_r[j] * sl
                y[ic + n6] = e_r[j] * zi + e_i[j] * zr + g_i[j] * nun[e] + h_i[j] * sl
        qn = math.sqrt(y[3] ** 2 + y[4] ** 2 + y[5] ** 2 + y[6] ** 2)
        for d in range(3, 7):
            y[d] /= qn
        if not ok:
            status = STATUS_NONFINITE
            break
        nstep += 1
        t += dt
        # the reference stays within r_s of x̄ + ξ_Q: past it (it runs ahead while the vehicle slows down, behind while
        # it speeds up) its stages are moved back together, and the phasors with them
        g0, g1, g2 = y[XS] - y[0] - y[HL + 8], y[XS + 1] - y[1] - y[HL + 9], y[XS + 2] - y[2] - y[HL + 10]
        gap = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
        if gap > m.transfer[TR_RS]:
            sc = 1.0 - m.transfer[TR_RS] / gap
            g0, g1, g2 = sc * g0, sc * g1, sc * g2
            for k in range(3):
                y[XS_F + 3 * k] -= g0
                y[XS_F + 3 * k + 1] -= g1
                y[XS_F + 3 * k + 2] -= g2
            for c in range(nc):
                dl = kx[c] * g0 + ky[c] * g1  # −k·(−g)
                cr_, ci_ = math.cos(dl), math.sin(dl)
                pr[c], pi[c] = pr[c] * cr_ - pi[c] * ci_, pr[c] * ci_ + pi[c] * cr_
        ax, ay = y[XS] - x0, y[XS + 1] - x1  # the reference's actual move: the exact phases follow it
        for c in range(nc):
            theta[c] += omega[c] * dt - (kx[c] * ax + ky[c] * ay)
        if resync:
            for c in range(nc):
                pr[c] = amp[c] * math.cos(theta[c])
                pi[c] = amp[c] * math.sin(theta[c])
        if rec_every > 0 and (step + 1) % rec_every == 0:
            i = rec_start + (step + 1) // rec_every
            total_pose(y, rec[b, i])
            e = 0.0
            for c in range(nc):
                e += pr[c]
            eta[b, i] = e
    s.status[b] = status
    s.t[b] = t
    s.steps[b] = nstep
    for d in range(10):
        s.act[b, d] = act[d]
    for c in range(nc):
        s.theta[b, c0 + c] = theta[c]
        s.phasor[b, c0 + c] = complex(pr[c], pi[c])


@hot(fastmath=True)
def _advance_sims(m, s, commands, n_steps, rec_every, rec, eta, rec_start, lo, hi, wk):
    """Advance simulations lo … hi − 1 one after another with the work arrays wk (inlined per simulation).

    Compiled without reference counting (:mod:`hydro.sim.jit`).
    """
    for b in range(lo, hi):
        advance_one(m, s, b, commands[b], n_steps, rec_every, rec, eta, rec_start, wk)


@njit(cache=True, error_model="numpy")
def _advance_range(m, s, commands, n_steps, rec_every, rec, eta, rec_start, lo, hi):
    """Advance simulations lo … hi − 1 with one set of work arrays, made here (:func:`_advance_sims`)."""
    _advance_sims(m, s, commands, n_steps, rec_every, rec, eta, rec_start, lo, hi, work_arrays(m))


@njit(cache=True, parallel=True, error_model="numpy")
def advance(m, s, commands, n_steps, rec_every, rec, eta, rec_start):
    """Advance every simulation of the batch ``n_steps`` physics steps with ``commands`` (nb, 10) held."""
    nb = s.y.shape[0]
    nchunk = min(nb, N_CHUNKS)
    for ch in prange(nchunk):
        _advance_range(m, s, commands, n_steps, rec_every, rec, eta, rec_start, ch * nb // nchunk,
                       (ch + 1) * nb // nchunk)
