"""The plain-numpy twin of the time-domain kernel (:func:`advance_numpy`), slow and direct, for the tests."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from hydro.vehicle_kernel import RAD0, RESYNC_STEPS, STATUS_LEFT_TABLE, STATUS_OK
from hydro.vehicle_table import depth_factor_vec

if TYPE_CHECKING:
    from hydro.vehicle import VehicleModel, VehicleState


def _rot_np(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _weights_np(ax: np.ndarray, v: float) -> np.ndarray:
    """Linear-interpolation weights of the nodes of ``ax`` at ``v``."""
    if len(ax) == 1:
        return np.ones(1)
    return np.array([np.interp(v, ax, row) for row in np.eye(len(ax))])


def _inside_np(m: VehicleModel, p: np.ndarray) -> bool:
    """Whether p lies in the table's box (an axis of one node is free), as the kernel's refresh decides."""
    tol = 1e-6
    tops = (m.xs[-1], m.ys[-1], max(m.zs[-1], m.z_hold))
    return all(len(ax) == 1 or ax[0] - tol <= v <= top + tol
               for ax, v, top in zip((m.xs, m.ys, m.zs), p, tops, strict=True))


def _interp_np(m: VehicleModel, p: np.ndarray, mass_rb: np.ndarray) -> tuple[np.ndarray, ...]:
    """Table at p by tensor-product linear weights (numpy twin of the kernel's refresh)."""
    wx, wy, wz = _weights_np(m.xs, p[0]), _weights_np(m.ys, p[1]), _weights_np(m.zs, p[2])
    w3 = np.einsum("i,j,k->ijk", wx, wy, wz)
    xh, yh = np.clip(p[0], -m.hull[0], m.hull[0]), np.clip(p[1], -m.hull[1], m.hull[1])
    dist = math.hypot(p[0] - xh, p[1] - yh)
    rs = np.exp(1j * (m.k * ((p[0] - xh) * m.cos_b + (p[1] - yh) * m.sin_b) - m.k * dist))
    ro = np.exp(1j * (m.k * (p[0] * m.cos_b + p[1] * m.sin_b) - m.k * dist))
    xt = (np.einsum("ijk,ijkcd->cd", w3, m.env_s) * rs[:, None] + np.einsum("ijk,ijkcd->cd", w3, m.env_o) * ro[:, None]
          + np.einsum("k,kcd->cd", wz, m.env_inc))
    ut = np.einsum("k,kcd->cd", wz, m.vel_inc)
    f = np.asarray(depth_factor_vec(m.k, float(p[2]), m.depth))
    xt, ut = xt * f[:, None], ut * f[:, None]
    ainf = np.einsum("ijk,ijkde->de", w3, m.a_inf)
    cr = np.einsum("ijk,ijkpde->pde", w3, m.rad)
    return xt, ut, np.linalg.inv(mass_rb + ainf), ainf, cr


def _rhs_np(m: VehicleModel, s: VehicleState, b: int, minv: np.ndarray, ainf: np.ndarray, frad: np.ndarray,
            fw: np.ndarray, uw: np.ndarray, tau: np.ndarray, vol: np.ndarray, y: np.ndarray) -> np.ndarray:
    rot = _rot_np(y[3:7])
    tr = np.kron(np.eye(2), rot)
    nu_s = y[7:13]
    nu_b = tr.T @ nu_s
    q = y[3:7]
    om_s = nu_s[3:]
    qdot = 0.5 * np.array([-om_s @ q[1:], *(q[0] * om_s + np.cross(om_s, q[1:]))])
    vbar = y[13:16]
    vbar_dot = m.munk_rate * (nu_s[:3] - vbar)
    v, om = nu_b[:3], nu_b[3:]
    vr = v - rot.T @ (uw + s.cur[b])
    rho_gv, weight, bg, rg = s.phys[b]
    ez = rot.T @ np.array([0.0, 0.0, 1.0])
    f_b = np.zeros(6)
    f_b[:3] += (rho_gv - weight) * ez
    f_b[3:] += np.cross([0.0, 0.0, bg], rho_gv * ez)
    for i in range(len(vol)):
        f_b[:3] += rg * vol[i] * ez
        f_b[3:] += np.cross(m.eng_pos[i], rg * vol[i] * ez)
    f_b[:3] -= s.quad[b, :3] * np.abs(vr) * vr
    f_b[3:] -= s.quad[b, 3:] * np.abs(om) * om
    f_b += tau - s.lind[b] @ nu_b
    inertia_s = rot @ np.diag(np.diag(s.mrb[b])[3:]) @ rot.T
    slow = vbar - s.cur[b]
    pot = fw - frad
    pot[3:] -= np.cross(slow, ainf[:3, :3] @ slow)
    axis = rot[:, 2]
    pot[3:] -= (pot[3:] @ axis) * axis  # no pressure moment about the axis of a hull of revolution
    f_s = tr @ f_b + pot
    f_s[3:] -= np.cross(om_s, inertia_s @ om_s)
    return np.concatenate([nu_s[:3], qdot, minv @ f_s, vbar_dot])


def _actuate_np(m: VehicleModel, act: np.ndarray, cmd: np.ndarray, dt: float) -> np.ndarray:
    lim = m.thr_lim
    act[:4] += (1 - np.exp(-dt / lim[:, 1])) * (np.clip(cmd[:4], -lim[:, 0], lim[:, 0]) - act[:4])
    act[4:8] += (1 - np.exp(-dt / lim[:, 3])) * (np.clip(cmd[4:8], -lim[:, 2], lim[:, 2]) - act[4:8])
    rate = np.clip(cmd[8:10], -m.eng_lim[:, 1], m.eng_lim[:, 1])
    act[8:10] = np.clip(act[8:10] + rate * dt, -m.eng_lim[:, 0], m.eng_lim[:, 0])
    f = act[:4, None] * (np.cos(act[4:8])[:, None] * m.thr_dir + np.sin(act[4:8])[:, None] * np.array([0, 0, 1.0]))
    return np.concatenate([f.sum(axis=0), np.cross(m.thr_pos, f).sum(axis=0)])


def advance_numpy(m: VehicleModel, s: VehicleState, commands: np.ndarray, n_steps: int) -> np.ndarray:
    """Plain-numpy twin of :func:`advance` (one simulation at a time, no recording); returns the states (nb, n, 13)."""
    dt = m.sim_dt
    nb = s.y.shape[0]
    wf = 1.0 / m.filter_s if m.filter_s > 0.0 else 0.0
    nj = len(m.sigma)
    out = np.zeros((nb, n_steps, 13))
    for b in range(nb):
        cache = _interp_np(m, s.ref[b], s.mrb[b]) if np.all(np.isfinite(s.ref[b])) else None
        for i in range(n_steps):
            if s.status[b] != STATUS_OK:
                out[b, i:] = np.nan
                break
            y = s.y[b]
            pbar = s.pbar[b, :3].copy()
            if cache is None or np.sum((pbar - s.ref[b]) ** 2) > m.refresh_m**2:
                if not _inside_np(m, pbar):
                    s.status[b] = STATUS_LEFT_TABLE
                    out[b, i:] = np.nan
                    break
                cache = _interp_np(m, pbar, s.mrb[b])
                s.ref[b] = pbar
            xt, ut, minv, ainf, cr = cache
            tau = _actuate_np(m, s.act[b], commands[b], dt)
            if wf > 0.0:
                prate = s.pbar[b, 3:] + dt * (wf * wf * (y[:3] - pbar) - 2.0 * wf * s.pbar[b, 3:])
                dpb = dt * prate
            else:
                prate, dpb = np.zeros(3), y[:3] + dt * y[7:10] - pbar
            dl = -0.5 * m.k * (m.cos_b * dpb[0] + m.sin_b * dpb[1])
            pm = s.phasor[b] * np.exp(0.5j * m.omega * dt) * (1 - 0.5 * dl**2 + 1j * dl)
            tm = s.t[b] + 0.5 * dt
            g = 0.5 * (1 - math.cos(math.pi * tm / m.ramp_s)) if tm < m.ramp_s else 1.0
            fw = g * np.real(pm @ xt)
            uw = g * np.real(pm @ ut)
            vol = s.act[b, 8:10]
            lam = -m.sigma + 1j * m.omc
            z = y[RAD0:RAD0 + 6 * nj].reshape(nj, 6) + 1j * y[RAD0 + 6 * nj:].reshape(nj, 6)
            nu_n = y[7:13].copy()
            eh = np.exp(lam * 0.5 * dt)[:, None]
            z_mid = eh * z + ((eh - 1) / lam[:, None]) * nu_n[None, :]
            frad = np.einsum("pde,pe->d", cr, z_mid.real)
            rb = y[:RAD0]
            k1 = _rhs_np(m, s, b, minv, ainf, frad, fw, uw, tau, vol, rb)
            k2 = _rhs_np(m, s, b, minv, ainf, frad, fw, uw, tau, vol, rb + 0.5 * dt * k1)
            k3 = _rhs_np(m, s, b, minv, ainf, frad, fw, uw, tau, vol, rb + 0.5 * dt * k2)
            k4 = _rhs_np(m, s, b, minv, ainf, frad, fw, uw, tau, vol, rb + dt * k3)
            y[:RAD0] += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            ef = np.exp(lam * dt)[:, None]
            lam2 = lam[:, None]
            slope = ((y[7:13] - nu_n) / dt)[None, :]
            z = ef * z + (ef - 1) / lam2 * nu_n[None, :] + (ef - 1 - lam2 * dt) / lam2**2 * slope
            y[RAD0:RAD0 + 6 * nj] = z.real.ravel()
            y[RAD0 + 6 * nj:] = z.imag.ravel()
            y[3:7] /= np.linalg.norm(y[3:7])
            s.steps[b] += 1
            s.t[b] += dt
            s.pbar[b] = np.concatenate([pbar + dpb, prate])
            dl = -m.k * (m.cos_b * dpb[0] + m.sin_b * dpb[1])
            s.theta[b] += m.omega * dt + dl
            if s.steps[b] % RESYNC_STEPS == 0:
                s.phasor[b] = s.amp[b] * np.exp(1j * s.theta[b])
            else:
                s.phasor[b] = s.phasor[b] * np.exp(1j * m.omega * dt) * (1 - 0.5 * dl**2 + 1j * (dl - dl**3 / 6))
            out[b, i] = y[:13]
    return out
