"""The kernel's look-up of the coefficient table at the slow position (:func:`refresh`) and its small helpers."""

from __future__ import annotations

import math

from hydro.sim.jit import hot


@hot()
def bracket(ax, v):
    """Lower and upper node index along ``ax`` around v and the weight of the upper one (clamped to [0, 1])."""
    n = ax.shape[0]
    if n == 1:
        return 0, 0, 0.0
    i = 0
    while i < n - 2 and v > ax[i + 1]:
        i += 1
    t = (v - ax[i]) / (ax[i + 1] - ax[i])
    return i, i + 1, min(max(t, 0.0), 1.0)


@hot()
def depth_decay(k, z, depth):
    """f(z) of a linear wave's potential and f'(z)/f(z): e^{kz} (k), or cosh(k(z + h))/cosh(kh) (k tanh k(z + h))."""
    if math.isinf(depth) or k * depth > 20.0:
        return math.exp(k * z), k
    return math.cosh(k * (z + depth)) / math.cosh(k * depth), k * math.tanh(k * (z + depth))


@hot()
def stokes_decay(k, z, depth):
    """Depth factor of the Stokes drift, U_s = a²ωk · this: e^{2kz}, or cosh 2k(z + h) / (2 sinh² kh)."""
    if math.isinf(depth) or k * depth > 20.0:
        return math.exp(2.0 * k * z)
    return math.cosh(2.0 * k * (z + depth)) / (2.0 * math.sinh(k * depth) ** 2)


@hot()
def invert6(w, out):
    """Invert the 6×6 matrix w[:, :6] into out (Gauss–Jordan, partial pivoting; w (6, 12) is overwritten).

    Written out so the kernel has no raising path: a singular matrix gives non-finite values, reported as a
    non-finite state.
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


@hot()
def inside(m, p, tol):
    """Whether the position p (ship frame) lies within the table, give or take ``tol`` (m).

    An axis of one node holds at any position.
    """
    return not ((m.xs.shape[0] > 1 and (p[0] < m.xs[0] - tol or p[0] > m.xs[-1] + tol))
                or (m.ys.shape[0] > 1 and (p[1] < m.ys[0] - tol or p[1] > m.ys[-1] + tol))
                or (m.zs.shape[0] > 1 and (p[2] < m.zs[0] - tol or p[2] > max(m.zs[-1], m.z_hold) + tol)))


@hot()
def refresh_radiation(m, s, b, p, wi):
    """Interpolate the table's radiation part at the slow position p into simulation b's cache.

    A∞ (ship axes), the memory residues, (M_RB + A∞)⁻¹ and the ship's share of the mean drift per m² without its
    f(z)² (dre); ``ref_rad`` = p. These vary over the table's nodes (the hull's metres) and kick nothing when they
    change (the loads do: :func:`refresh_loads`), so they are refreshed every ``radiation_refresh_m``. False if p
    is outside the table. ``wi`` (6, 12): work array.
    """
    if not inside(m, p, 1e-6):
        return False
    i0, i1, tx = bracket(m.xs, p[0])
    j0, j1, ty = bracket(m.ys, p[1])
    k0, k1, tz = bracket(m.zs, min(p[2], m.zs[-1]))
    nj = m.sigma.shape[0]
    ainf, cr = s.ainf[b], s.cr[b]
    ainf[:, :] = 0.0
    cr[:, :] = 0.0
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
                ai, rc = m.a_inf[ii, jj, kk], m.rad[ii, jj, kk]
                for d in range(6):
                    for e in range(6):
                        ainf[d, e] += w * ai[d, e]
                for j in range(nj):
                    for d in range(6):
                        for e in range(6):
                            cr[d, 6 * j + e] += w * rc[j, d, e]
    if m.drift.shape[0] > 0:  # the ship's share of the mean drift: bilinear on x, y, linear over its depth layers
        c0, c1 = s.active[b, 0], s.active[b, 1]
        dre = s.dre[b]
        dre[:, :] = 0.0
        l0, l1, tl = bracket(m.drift_z, p[2])
        for ii, wx in ((i0, 1.0 - tx), (i1, tx)):
            for jj, wy in ((j0, 1.0 - ty), (j1, ty)):
                for ll, wl in ((l0, 1.0 - tl), (l1, tl)):
                    w = wx * wy * wl
                    if w == 0.0:
                        continue
                    tab = m.drift[ii, jj, ll]
                    for c in range(c0, c1):
                        for d in range(6):
                            dre[c, d] += w * tab[c, d]
    mi = s.minv[b]
    for d in range(6):
        for e in range(6):
            wi[d, e] = s.mrb[b, d, e] + ainf[d, e]
    invert6(wi, mi)
    for d in range(3):
        s.ref_rad[b, d] = p[d]
    return True


@hot()
def refresh_loads(m, s, b, p, wc):
    """Interpolate the wave loads at the slow position p into simulation b's cache; False if p is outside the table.

    Per component, relative to the incident wave at p: the ship's scattered and outgoing load envelopes
    (trilinear) with their phases put back (the scattered wave's from the nearest hull point, and e^{−ikd}), plus
    the AUH-alone load (linear in depth), times the waves' depth decay f(z) (xt); the square root of each
    component's Stokes drift per m² (sd); the mean drift f(z)² dre (dr); ``ref`` = p. Every jump of the loads
    kicks the seakeeping layer's free translation, so they follow p every ``refresh_m`` (1 cm). ``wc`` (2, nc)
    complex: work array.
    """
    if not inside(m, p, 1e-6):
        return False
    i0, i1, tx = bracket(m.xs, p[0])
    j0, j1, ty = bracket(m.ys, p[1])
    k0, k1, tz = bracket(m.zs, min(p[2], m.zs[-1]))
    xt, sd = s.xt[b], s.sd[b]
    xt[:, :] = 0.0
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
                if m.scatter_on[ii, jj, kk]:
                    for c in range(c0, c1):
                        fs, fo = w * rs[c], w * ro[c]
                        for d in range(6):
                            xt[c, d] += fs * es[c, d] + fo * eo[c, d]
                else:  # past the multibody grid: the outgoing part only
                    for c in range(c0, c1):
                        fo = w * ro[c]
                        for d in range(6):
                            xt[c, d] += fo * eo[c, d]
    for kk, wz in ((k0, 1.0 - tz), (k1, tz)):
        if wz == 0.0:
            continue
        for c in range(c0, c1):
            for d in range(6):
                xt[c, d] += wz * m.env_inc[kk, c, d]
    has_drift = m.drift.shape[0] > 0
    for c in range(c0, c1):  # the wave's depth decay at p, divided out of the table
        f, _ = depth_decay(m.k[c], p[2], m.depth)
        for d in range(6):
            xt[c, d] *= f
        sd[c] = math.sqrt(m.omega[c] * m.k[c] * stokes_decay(m.k[c], p[2], m.depth))
        if has_drift:
            for d in range(6):
                s.dr[b, c, d] = f * f * s.dre[b, c, d]
    for d in range(3):
        s.ref[b, d] = p[d]
    return True


@hot()
def refresh(m, s, b, p, wc, wi):
    """Both refreshes at p (:func:`refresh_radiation`, then :func:`refresh_loads`); False if p is outside the table.

    ``wc`` (2, nc) complex and ``wi`` (6, 12): work arrays.
    """
    if not refresh_radiation(m, s, b, p, wi):
        return False
    return refresh_loads(m, s, b, p, wc)
