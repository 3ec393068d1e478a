"""The numba kernel of the time-domain model (:mod:`hydro.vehicle`).

RK4 of the rigid body, exact radiation states, the wave pass and the actuators; batched and parallel over
simulations (:func:`advance`).

The arrays it reads are :class:`hydro.vehicle.VehicleModel` and :class:`hydro.vehicle.VehicleState`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

RESYNC_STEPS = 500
"""Steps between exact re-synchronisations of the wave phasors."""
RAD0 = 16
"""Index of the first radiation state: position 3, quaternion 4, ν 6, slow velocity 3."""
N_COMMANDS = 10
"""Command vector: thrust (4, N), vectoring angle (4, rad), buoyancy-engine volume rate (2, m³/s)."""
STATUS_OK, STATUS_LEFT_TABLE, STATUS_NONFINITE = 0, 1, 2
STATUS_TEXT = {STATUS_OK: "ok", STATUS_LEFT_TABLE: "left the coefficient table", STATUS_NONFINITE: "non-finite state"}
_FAST = {"reassoc", "contract", "arcp", "nsz"}
"""LLVM fast-math flags of the kernels: reordering for SIMD, but NaN and infinity stay detectable."""
FASTMATH = _FAST
"""The kernel's fast-math flags (no ``nnan``/``ninf``: finiteness checks stay exact), for callers that inline it."""


@njit(cache=True, error_model="numpy")
def _bracket(ax, v):
    n = ax.shape[0]
    if n == 1:
        return 0, 0, 0.0
    i = 0
    while i < n - 2 and v > ax[i + 1]:
        i += 1
    t = (v - ax[i]) / (ax[i + 1] - ax[i])
    return i, i + 1, min(max(t, 0.0), 1.0)


@njit(cache=True, error_model="numpy")
def _depth_decay(k, z, depth):
    """f(z) of a linear wave's potential: e^{kz}, or cosh(k(z + h))/cosh(kh) (as hydro.farfield.depth_factor)."""
    if math.isinf(depth) or k * depth > 20.0:
        return math.exp(k * z)
    return math.cosh(k * (z + depth)) / math.cosh(k * depth)


@njit(cache=True, error_model="numpy")
def _refresh(m, s, b, p, wc, wi):
    """Interpolate the table at position p into the per-simulation cache of simulation b.

    ``wc`` (2, nc) complex and ``wi`` (6, 12): work arrays (see :func:`work_arrays`).
    """
    tol = 1e-6  # an axis of one node holds its coefficients whatever the position along it
    if ((m.xs.shape[0] > 1 and (p[0] < m.xs[0] - tol or p[0] > m.xs[-1] + tol))
            or (m.ys.shape[0] > 1 and (p[1] < m.ys[0] - tol or p[1] > m.ys[-1] + tol))
            or (m.zs.shape[0] > 1 and (p[2] < m.zs[0] - tol or p[2] > max(m.zs[-1], m.z_hold) + tol))):
        return False
    i0, i1, tx = _bracket(m.xs, p[0])
    j0, j1, ty = _bracket(m.ys, p[1])
    k0, k1, tz = _bracket(m.zs, min(p[2], m.zs[-1]))
    nj = m.sigma.shape[0]
    xt, ut, ainf, cr = s.xt[b], s.ut[b], s.ainf[b], s.cr[b]
    xt[:, :] = 0.0
    ut[:, :] = 0.0
    ainf[:, :] = 0.0
    cr[:, :] = 0.0
    # phases of the scattered and the radiated waves relative to the incident one at p
    xh = min(max(p[0], -m.hull[0]), m.hull[0])
    yh = min(max(p[1], -m.hull[1]), m.hull[1])
    dist = math.hypot(p[0] - xh, p[1] - yh)
    c0, c1 = s.active[b, 0], s.active[b, 1]
    rs, ro = wc[0], wc[1]
    for c in range(c0, c1):
        kc = m.k[c]
        a_s = kc * ((p[0] - xh) * m.cos_b[c] + (p[1] - yh) * m.sin_b[c]) - kc * dist
        a_o = kc * (p[0] * m.cos_b[c] + p[1] * m.sin_b[c]) - kc * dist
        rs[c] = complex(math.cos(a_s), math.sin(a_s))
        ro[c] = complex(math.cos(a_o), math.sin(a_o))
    for ii, wx in ((i0, 1.0 - tx), (i1, tx)):
        if wx == 0.0:
            continue
        for jj, wy in ((j0, 1.0 - ty), (j1, ty)):
            if wy == 0.0:
                continue
            for kk, wz in ((k0, 1.0 - tz), (k1, tz)):
                if wz == 0.0:
                    continue
                w = wx * wy * wz
                es, eo = m.env_s[ii, jj, kk], m.env_o[ii, jj, kk]
                for c in range(c0, c1):
                    fs, fo = w * rs[c], w * ro[c]
                    for d in range(6):
                        xt[c, d] += fs * es[c, d] + fo * eo[c, d]
                ai, rc = m.a_inf[ii, jj, kk], m.rad[ii, jj, kk]
                for d in range(6):
                    for e in range(6):
                        ainf[d, e] += w * ai[d, e]
                for j in range(nj):
                    for d in range(6):
                        for e in range(6):
                            cr[d, 6 * j + e] += w * rc[j, d, e]
    for kk, wz in ((k0, 1.0 - tz), (k1, tz)):
        if wz == 0.0:
            continue
        for c in range(c0, c1):
            for d in range(6):
                xt[c, d] += wz * m.env_inc[kk, c, d]
            for d in range(3):
                ut[c, d] += wz * m.vel_inc[kk, c, d]
    for c in range(c0, c1):  # the wave's depth decay at p, divided out of the table
        f = _depth_decay(m.k[c], p[2], m.depth)
        for d in range(6):
            xt[c, d] *= f
        for d in range(3):
            ut[c, d] *= f
    mi = s.minv[b]
    for d in range(6):
        for e in range(6):
            wi[d, e] = s.mrb[b, d, e] + ainf[d, e]
    _inv6(wi, mi)
    for d in range(3):
        s.ref[b, d] = p[d]
    return True


@njit(cache=True, error_model="numpy")
def _inv6(w, out):
    """Invert the 6×6 matrix w[:, :6] into out (Gauss–Jordan, partial pivoting; w (6, 12) is overwritten).

    Written out rather than ``np.linalg.inv`` so the kernel has no raising path (a singular matrix gives
    non-finite values, which the kernel reports as a non-finite state).
    """
    for d in range(6):
        for e in range(6):
            w[d, 6 + e] = 1.0 if d == e else 0.0
    for col in range(6):
        piv, big = col, abs(w[col, col])
        for row in range(col + 1, 6):
            if abs(w[row, col]) > big:
                piv, big = row, abs(w[row, col])
        if piv != col:
            for e in range(12):
                w[col, e], w[piv, e] = w[piv, e], w[col, e]
        inv = 1.0 / w[col, col]
        for e in range(12):
            w[col, e] *= inv
        for row in range(6):
            if row != col:
                f = w[row, col]
                if f != 0.0:
                    for e in range(12):
                        w[row, e] -= f * w[col, e]
    for d in range(6):
        for e in range(6):
            out[d, e] = w[d, 6 + e]


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _rot_at(y, i, r):
    """Rotation matrix (body → ship axes) of the unit quaternion y[i:i+4] into r (3, 3), without a slice."""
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


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, y, dy, r, work):
    """dy/dt with the wave load fw, orbital velocity uw (ship axes) and thruster wrench tau (body) held.

    Newton–Euler in ship axes (inertial): (M_RB,s + A∞) ν̇_s = F_s − ω_s × (I_s ω_s), ν_s = (v, ω) in ship
    axes. The database's coefficients are those of the upright AUH in ship axes (yaw does not matter for the
    axisymmetric hull), so added mass, radiation memory and wave loads are used there as they are, mutually
    consistent at any attitude (a neutrally buoyant AUH follows the water): the linear-seakeeping reading of
    the data. Body-frame loads (restoring, buoyancy engines, drag, damping, thrusters) are turned with R.
    (M_RB,s + A∞)⁻¹ uses the unrotated inertia (O(roll², pitch²) in the rotational inertia); the gyroscopic
    term uses the exact I_s = R I_b Rᵀ. The Munk moment −v̄_r × (A∞ v̄_r) of manoeuvring uses the slowly
    varying velocity relative to the current v̄_r (a state, low-passed with ``munk_filter_s``) so that
    wave-frequency motion does not feed it. Written with scalars because it runs four times per step.
    """
    _rot_at(y, 3, r)
    vh0, vh1, vh2 = y[7], y[8], y[9]
    wh0, wh1, wh2 = y[10], y[11], y[12]
    dy[0], dy[1], dy[2] = vh0, vh1, vh2
    # quaternion kinematics with the angular velocity in ship axes: q̇ = ½ (0, ω_s) ⊗ q
    qw, qx, qy, qz = y[3], y[4], y[5], y[6]
    dy[3] = -0.5 * (wh0 * qx + wh1 * qy + wh2 * qz)
    dy[4] = 0.5 * (qw * wh0 + wh1 * qz - wh2 * qy)
    dy[5] = 0.5 * (qw * wh1 + wh2 * qx - wh0 * qz)
    dy[6] = 0.5 * (qw * wh2 + wh0 * qy - wh1 * qx)
    # slowly varying velocity, for the manoeuvring (Munk) moment
    kf = m.munk_rate
    dy[13] = kf * (vh0 - y[13])
    dy[14] = kf * (vh1 - y[14])
    dy[15] = kf * (vh2 - y[15])
    g0, g1, g2, g3, g4, g5 = frad[0], frad[1], frad[2], frad[3], frad[4], frad[5]  # radiation memory
    # body-frame velocities and the velocity relative to the water (orbital + current) for the drag
    v0 = r[0, 0] * vh0 + r[1, 0] * vh1 + r[2, 0] * vh2
    v1 = r[0, 1] * vh0 + r[1, 1] * vh1 + r[2, 1] * vh2
    v2 = r[0, 2] * vh0 + r[1, 2] * vh1 + r[2, 2] * vh2
    w0 = r[0, 0] * wh0 + r[1, 0] * wh1 + r[2, 0] * wh2
    w1 = r[0, 1] * wh0 + r[1, 1] * wh1 + r[2, 1] * wh2
    w2 = r[0, 2] * wh0 + r[1, 2] * wh1 + r[2, 2] * wh2
    cur, mrb = s.cur[b], s.mrb[b]
    c0, c1, c2 = uw[0] + cur[0], uw[1] + cur[1], uw[2] + cur[2]
    u0 = v0 - (r[0, 0] * c0 + r[1, 0] * c1 + r[2, 0] * c2)
    u1 = v1 - (r[0, 1] * c0 + r[1, 1] * c1 + r[2, 1] * c2)
    u2 = v2 - (r[0, 2] * c0 + r[1, 2] * c1 + r[2, 2] * c2)
    # body-frame loads: restoring (weight at the CG, buoyancy BG above it), buoyancy engines, drag, damping
    ph = s.phys[b]
    rho_gv, weight, bg, rg = ph[0], ph[1], ph[2], ph[3]
    ez0, ez1, ez2 = r[2, 0], r[2, 1], r[2, 2]  # Rᵀ e_z
    net = rho_gv - weight
    f3 = -bg * rho_gv * ez1
    f4 = bg * rho_gv * ez0
    f5 = 0.0
    for i in range(m.eng_pos.shape[0]):
        fb = rg * vol[i]
        net += fb
        px, py, pz = m.eng_pos[i, 0], m.eng_pos[i, 1], m.eng_pos[i, 2]
        f3 += fb * (py * ez2 - pz * ez1)
        f4 += fb * (pz * ez0 - px * ez2)
        f5 += fb * (px * ez1 - py * ez0)
    q = s.quad[b]
    f0 = net * ez0 - q[0] * abs(u0) * u0
    f1 = net * ez1 - q[1] * abs(u1) * u1
    f2 = net * ez2 - q[2] * abs(u2) * u2
    f3 -= q[3] * abs(w0) * w0
    f4 -= q[4] * abs(w1) * w1
    f5 -= q[5] * abs(w2) * w2
    ld = s.lind[b]
    f0 += tau[0] - (ld[0, 0] * v0 + ld[0, 1] * v1 + ld[0, 2] * v2 + ld[0, 3] * w0 + ld[0, 4] * w1 + ld[0, 5] * w2)
    f1 += tau[1] - (ld[1, 0] * v0 + ld[1, 1] * v1 + ld[1, 2] * v2 + ld[1, 3] * w0 + ld[1, 4] * w1 + ld[1, 5] * w2)
    f2 += tau[2] - (ld[2, 0] * v0 + ld[2, 1] * v1 + ld[2, 2] * v2 + ld[2, 3] * w0 + ld[2, 4] * w1 + ld[2, 5] * w2)
    f3 += tau[3] - (ld[3, 0] * v0 + ld[3, 1] * v1 + ld[3, 2] * v2 + ld[3, 3] * w0 + ld[3, 4] * w1 + ld[3, 5] * w2)
    f4 += tau[4] - (ld[4, 0] * v0 + ld[4, 1] * v1 + ld[4, 2] * v2 + ld[4, 3] * w0 + ld[4, 4] * w1 + ld[4, 5] * w2)
    f5 += tau[5] - (ld[5, 0] * v0 + ld[5, 1] * v1 + ld[5, 2] * v2 + ld[5, 3] * w0 + ld[5, 4] * w1 + ld[5, 5] * w2)
    # total load in ship axes: R f_b + waves − radiation memory − gyroscopic − Munk
    i0, i1, i2 = mrb[3, 3] * w0, mrb[4, 4] * w1, mrb[5, 5] * w2  # I_b ω_b
    l0 = r[0, 0] * i0 + r[0, 1] * i1 + r[0, 2] * i2  # R I_b ω_b = I_s ω_s
    l1 = r[1, 0] * i0 + r[1, 1] * i1 + r[1, 2] * i2
    l2 = r[2, 0] * i0 + r[2, 1] * i1 + r[2, 2] * i2
    s0, s1, s2 = y[13] - cur[0], y[14] - cur[1], y[15] - cur[2]
    p0 = ainf[0, 0] * s0 + ainf[0, 1] * s1 + ainf[0, 2] * s2
    p1 = ainf[1, 0] * s0 + ainf[1, 1] * s1 + ainf[1, 2] * s2
    p2 = ainf[2, 0] * s0 + ainf[2, 1] * s1 + ainf[2, 2] * s2
    fs = work
    fs[0] = r[0, 0] * f0 + r[0, 1] * f1 + r[0, 2] * f2 + fw[0] - g0
    fs[1] = r[1, 0] * f0 + r[1, 1] * f1 + r[1, 2] * f2 + fw[1] - g1
    fs[2] = r[2, 0] * f0 + r[2, 1] * f1 + r[2, 2] * f2 + fw[2] - g2
    # potential-flow moment (waves − radiation memory − Munk): pressure acts normal to a hull of revolution,
    # so it has no moment about the hull's own axis n = R e_z; the upright-body data would give it one once
    # the AUH tilts (and spin it up), so that component is removed
    m0 = fw[3] - g3 - (s1 * p2 - s2 * p1)
    m1 = fw[4] - g4 - (s2 * p0 - s0 * p2)
    m2 = fw[5] - g5 - (s0 * p1 - s1 * p0)
    n0, n1, n2 = r[0, 2], r[1, 2], r[2, 2]
    mn = m0 * n0 + m1 * n1 + m2 * n2
    fs[3] = r[0, 0] * f3 + r[0, 1] * f4 + r[0, 2] * f5 + m0 - mn * n0 - (wh1 * l2 - wh2 * l1)
    fs[4] = r[1, 0] * f3 + r[1, 1] * f4 + r[1, 2] * f5 + m1 - mn * n1 - (wh2 * l0 - wh0 * l2)
    fs[5] = r[2, 0] * f3 + r[2, 1] * f4 + r[2, 2] * f5 + m2 - mn * n2 - (wh0 * l1 - wh1 * l0)
    for d in range(6):
        acc = 0.0
        for e in range(6):
            acc += minv[d, e] * fs[e]
        dy[7 + d] = acc


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _actuate(m, act, cmd, dt, lag, trig, tau):
    """Advance the actuator states one step toward the commands and return their body-frame wrench in tau.

    ``lag`` (8,): the per-step first-order factors 1 − e^{−dt/τ}; ``trig`` (4, 3): the last vectoring angle
    with its cosine and sine (recomputed only when the angle moves).
    """
    for i in range(4):
        tmax, vmax = m.thr_lim[i, 0], m.thr_lim[i, 2]
        tc = min(max(cmd[i], -tmax), tmax)
        act[i] += lag[i] * (tc - act[i])
        ac = min(max(cmd[4 + i], -vmax), vmax)
        act[4 + i] += lag[4 + i] * (ac - act[4 + i])
        if abs(act[4 + i] - trig[i, 0]) > 1e-12:
            trig[i, 0], trig[i, 1], trig[i, 2] = act[4 + i], math.cos(act[4 + i]), math.sin(act[4 + i])
    for i in range(2):
        vmax, rmax = m.eng_lim[i, 0], m.eng_lim[i, 1]
        rate = min(max(cmd[8 + i], -rmax), rmax)
        act[8 + i] = min(max(act[8 + i] + rate * dt, -vmax), vmax)
    for d in range(6):
        tau[d] = 0.0
    for i in range(4):
        ca, sa = trig[i, 1], trig[i, 2]
        f0 = act[i] * ca * m.thr_dir[i, 0]
        f1 = act[i] * ca * m.thr_dir[i, 1]
        f2 = act[i] * sa
        px, py, pz = m.thr_pos[i, 0], m.thr_pos[i, 1], m.thr_pos[i, 2]
        tau[0] += f0
        tau[1] += f1
        tau[2] += f2
        tau[3] += py * f2 - pz * f1
        tau[4] += pz * f0 - px * f2
        tau[5] += px * f1 - py * f0


@njit(cache=True, error_model="numpy")
def _unpack(s, b, xr, xi, c0, nc):
    """Copy the refreshed complex tables of simulation b's nc active components c0… into real (9, ≥ nc) arrays."""
    for c in range(nc):
        for d in range(6):
            xr[d, c] = s.xt[b, c0 + c, d].real
            xi[d, c] = s.xt[b, c0 + c, d].imag
        for d in range(3):
            xr[6 + d, c] = s.ut[b, c0 + c, d].real
            xi[6 + d, c] = s.ut[b, c0 + c, d].imag


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _matvec6(a, x, out):
    """Out (6,) = a (6, n) @ x (n,), six contiguous dot products in one sweep."""
    g0 = g1 = g2 = g3 = g4 = g5 = 0.0
    for i in range(x.shape[0]):
        xi = x[i]
        g0 += a[0, i] * xi
        g1 += a[1, i] * xi
        g2 += a[2, i] * xi
        g3 += a[3, i] * xi
        g4 += a[4, i] * xi
        g5 += a[5, i] * xi
    out[0], out[1], out[2], out[3], out[4], out[5] = g0, g1, g2, g3, g4, g5


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _wave_pass(xr, xi, pr, pi, hr, hi, fr, fi, kx, ky, dx, dy, out):
    """One sweep over the components: mid-step load and orbital velocity (9,) into ``out``; phasors advanced.

    The phasors (pr + i pi) are advanced in place to the end of the step.

    The phasor of component c turns by e^{iω dt} in time and by e^{iδ}, δ = −k(cos β Δx + sin β Δy), along
    the filtered path; e^{iδ} is taken by its Taylor series (|δ| ≪ 1: 2nd order at mid-step, 3rd at the end).
    """
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = 0.0
    for c in range(pr.shape[0]):
        dl = -(kx[c] * dx + ky[c] * dy)
        h = 0.5 * dl
        er, ei = 1.0 - 0.5 * h * h, h
        br = hr[c] * er - hi[c] * ei
        bi = hr[c] * ei + hi[c] * er
        p_r, p_i = pr[c], pi[c]
        qr = p_r * br - p_i * bi
        qi = p_r * bi + p_i * br
        a0 += xr[0, c] * qr - xi[0, c] * qi
        a1 += xr[1, c] * qr - xi[1, c] * qi
        a2 += xr[2, c] * qr - xi[2, c] * qi
        a3 += xr[3, c] * qr - xi[3, c] * qi
        a4 += xr[4, c] * qr - xi[4, c] * qi
        a5 += xr[5, c] * qr - xi[5, c] * qi
        a6 += xr[6, c] * qr - xi[6, c] * qi
        a7 += xr[7, c] * qr - xi[7, c] * qi
        a8 += xr[8, c] * qr - xi[8, c] * qi
        er, ei = 1.0 - 0.5 * dl * dl, dl - dl * dl * dl / 6.0
        br = fr[c] * er - fi[c] * ei
        bi = fr[c] * ei + fi[c] * er
        pr[c] = p_r * br - p_i * bi
        pi[c] = p_r * bi + p_i * br
    out[0], out[1], out[2], out[3], out[4] = a0, a1, a2, a3, a4
    out[5], out[6], out[7], out[8] = a5, a6, a7, a8


N_CHUNKS = 64
"""A batch is stepped in at most this many chunks of simulations, each with its own work array."""


@njit(cache=True)
def work_arrays(m):
    """The work arrays of :func:`_advance_one`, one set per thread and reused for every simulation it steps.

    Made once per batch chunk: a per-call ``np.empty`` would cost an allocation, and a reshape or a raising
    operation in the kernel would stop numba pruning the reference counts of every array of ``m`` and ``s``
    at each call (atomic operations that two threads fight over).
    """
    nc = m.omega.shape[0]
    n6 = 6 * m.sigma.shape[0]
    ws = np.empty(4 * RAD0 + (RAD0 + 12 * m.sigma.shape[0]) + 33 + 15 + 3 * nc + 12 + n6 + 6 + 8 + 16)
    return ws, np.empty((7, 3)), np.empty((2, 9, nc)), np.empty((2, nc), dtype=np.complex128), np.empty((6, 12))


@njit(cache=True, error_model="numpy")
def _take(ws, at, n):
    """The view ws[at:at + n] and the next offset (the work array carved without allocating)."""
    return ws[at:at + n], at + n


@njit(cache=True, inline="always", fastmath=_FAST, error_model="numpy")
def _advance_one(m, s, b, cmd, n_steps, rec_every, rec, eta, rec_start, wk):
    """Advance simulation b ``n_steps`` steps; ``wk``: private work arrays from :func:`work_arrays`."""
    ws, wr, wx, wc, wi = wk
    dt = m.sim_dt
    c0 = s.active[b, 0]
    nc = s.active[b, 1] - c0  # the active components c0 … c0 + nc − 1 (local index c ↔ component c0 + c)
    ny = s.y.shape[1]
    y = s.y[b]
    k1, at = _take(ws, 0, RAD0)
    k2, at = _take(ws, at, RAD0)
    k3, at = _take(ws, at, RAD0)
    k4, at = _take(ws, at, RAD0)
    tmp, at = _take(ws, at, ny)
    r = wr[0:3]
    work, at = _take(ws, at, 33)
    fwu, at = _take(ws, at, 9)
    tau, at = _take(ws, at, 6)
    fw, uw = fwu[0:6], fwu[6:9]
    # per-simulation scalars and small rows live in the thread's work array (no false sharing between threads)
    act, at = _take(ws, at, 10)
    pbar, at = _take(ws, at, 6)
    for d in range(10):
        act[d] = s.act[b, d]
    for d in range(6):
        pbar[d] = s.pbar[b, d]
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
    # per-step phasor turns and the exact propagators of the radiation states over dt/2 and dt
    sw = m.step_waves
    c1 = c0 + nc
    hr, hi, fr, fi = sw[0, c0:c1], sw[1, c0:c1], sw[2, c0:c1], sw[3, c0:c1]
    kx, ky = sw[4, c0:c1], sw[5, c0:c1]
    xr, xi = wx[0], wx[1]  # (9, ≥ nc)
    nj = m.sigma.shape[0]
    n6 = 6 * nj
    sq = m.step_poles
    eh_r, eh_i, gh_r, e_r, e_i, g_r, g_i, h_r, h_i = sq[0], sq[1], sq[2], sq[3], sq[4], sq[5], sq[6], sq[7], sq[8]
    nun, at = _take(ws, at, 6)
    frad, at = _take(ws, at, 6)
    xmid, at = _take(ws, at, n6)
    if not math.isnan(s.ref[b, 0]):
        _unpack(s, b, xr, xi, c0, nc)
    dpb, at = _take(ws, at, 3)
    prate, at = _take(ws, at, 3)
    wf = 1.0 / m.filter_s if m.filter_s > 0.0 else 0.0
    lag, at = _take(ws, at, 8)
    trig = wr[3:7]
    for i in range(4):
        lag[i] = 1.0 - math.exp(-dt / m.thr_lim[i, 1])
        lag[4 + i] = 1.0 - math.exp(-dt / m.thr_lim[i, 3])
        trig[i, 0], trig[i, 1], trig[i, 2] = act[4 + i], math.cos(act[4 + i]), math.sin(act[4 + i])
    status = s.status[b]
    # views made once, not per step (each view costs an atomic reference count)
    vol = act[8:10]
    minv, ainf, cr = s.minv[b], s.ainf[b], s.cr[b]
    for step in range(n_steps):
        if status != STATUS_OK:
            break
        moved = 0.0
        for d in range(3):
            moved += (pbar[d] - s.ref[b, d]) ** 2
        if not moved <= m.refresh_m ** 2:  # NaN ref: first step
            if not _refresh(m, s, b, pbar, wc, wi):
                status = STATUS_LEFT_TABLE
                break
            _unpack(s, b, xr, xi, c0, nc)
        _actuate(m, act, cmd, dt, lag, trig, tau)
        # the slowly varying position this step moves to (second-order low-pass of the CG position)
        for d in range(3):
            if wf > 0.0:  # critically damped 2nd-order filter: wave-frequency motion leaks ∝ 1/(ωτ)²
                prate[d] = pbar[3 + d] + dt * (wf * wf * (y[d] - pbar[d]) - 2.0 * wf * pbar[3 + d])
                dpb[d] = dt * prate[d]
            else:  # the instantaneous CG: p̄ goes to the predicted end-of-step position
                prate[d] = 0.0
                dpb[d] = y[d] + dt * y[7 + d] - pbar[d]
        # wave load at mid-step (the phasors advanced half a step in time and along the filtered path) and,
        # in the same pass, the phasors at the end of the step (one sweep over the components)
        resync = (nstep + 1) % RESYNC_STEPS == 0
        _wave_pass(xr, xi, pr, pi, hr, hi, fr, fi, kx, ky, dpb[0], dpb[1], fwu)
        tm = t + 0.5 * dt
        if tm < m.ramp_s:
            g = 0.5 * (1.0 - math.cos(math.pi * tm / m.ramp_s))
            for d in range(9):
                fwu[d] *= g
        # radiation memory at mid-step: the states propagated exactly over dt/2 with ν held
        for d in range(6):
            nun[d] = y[7 + d]
        for j in range(nj):
            for e in range(6):
                ic = RAD0 + 6 * j + e
                xmid[6 * j + e] = eh_r[j] * y[ic] - eh_i[j] * y[ic + n6] + gh_r[j] * nun[e]
        _matvec6(cr, xmid, frad)
        # RK4 of the rigid body (16 states) with the wave, radiation and actuator loads held
        _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, y, k1, r, work)
        for j in range(RAD0):
            tmp[j] = y[j] + 0.5 * dt * k1[j]
        _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, tmp, k2, r, work)
        for j in range(RAD0):
            tmp[j] = y[j] + 0.5 * dt * k2[j]
        _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, tmp, k3, r, work)
        for j in range(RAD0):
            tmp[j] = y[j] + dt * k3[j]
        _rhs(m, s, b, minv, ainf, frad, fw, uw, tau, vol, tmp, k4, r, work)
        ok = True
        for j in range(RAD0):
            y[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            if not math.isfinite(y[j]):
                ok = False
        # radiation states over the step, exactly for ν linear between the step's ends:
        # z ← E z + G ν_n + H (ν_{n+1} − ν_n)/dt, z = x_c + i x_s, E = e^{λ dt}, λ = −σ + iω_c
        for j in range(nj):
            for e in range(6):
                ic = RAD0 + 6 * j + e
                zr, zi = y[ic], y[ic + n6]
                sl = (y[7 + e] - nun[e]) / dt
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
        for d in range(3):
            pbar[d] += dpb[d]
            pbar[3 + d] = prate[d]
        for c in range(nc):
            theta[c] += omega[c] * dt - (kx[c] * dpb[0] + ky[c] * dpb[1])
        if resync:  # exact phasors from the accumulated phases
            for c in range(nc):
                pr[c] = amp[c] * math.cos(theta[c])
                pi[c] = amp[c] * math.sin(theta[c])
        if rec_every > 0 and (step + 1) % rec_every == 0:
            i = rec_start + (step + 1) // rec_every
            for d in range(13):
                rec[b, i, d] = y[d]
            e = 0.0
            for c in range(nc):
                e += pr[c]
            eta[b, i] = e
    s.status[b] = status
    s.t[b] = t
    s.steps[b] = nstep
    for d in range(10):
        s.act[b, d] = act[d]
    for d in range(6):
        s.pbar[b, d] = pbar[d]
    for c in range(nc):
        s.theta[b, c0 + c] = theta[c]
        s.phasor[b, c0 + c] = complex(pr[c], pi[c])


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _advance_range(m, s, commands, n_steps, rec_every, rec, eta, rec_start, lo, hi):
    """Advance simulations lo … hi − 1 one after another with one set of work arrays.

    The per-simulation code is inlined, so the arrays of ``m`` and ``s`` are reference-counted once per call,
    not once per simulation.
    """
    wk = work_arrays(m)
    for b in range(lo, hi):
        _advance_one(m, s, b, commands[b], n_steps, rec_every, rec, eta, rec_start, wk)


@njit(cache=True, parallel=True, error_model="numpy")
def advance(m, s, commands, n_steps, rec_every, rec, eta, rec_start):
    """Advance every simulation of the batch ``n_steps`` physics steps with ``commands`` (nb, 10) held.

    Every ``rec_every`` steps (0: never) the position, quaternion and ν_s (13) go to ``rec[b, i]`` and the
    incident elevation at the AUH to ``eta[b, i]``, i counted from ``rec_start``.
    """
    nb = s.y.shape[0]
    nchunk = min(nb, N_CHUNKS)
    for ch in prange(nchunk):
        _advance_range(m, s, commands, n_steps, rec_every, rec, eta, rec_start, ch * nb // nchunk,
                       (ch + 1) * nb // nchunk)
