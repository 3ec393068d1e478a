"""The kernel's look-up of the coefficient table at the slow position (:func:`refresh`) and its small helpers."""

from __future__ import annotations

import math

import numpy as np

from hydro.constants import DEEP_KH
from hydro.sim.jit import hot


@hot()
def bracket(ax, v):
    """Lower and upper node index along ``ax`` around v and the weight of the upper one (clamped to [0, 1])."""
    i0, i1, t, _ = slope_bracket(ax, v)
    return i0, i1, t


@hot()
def depth_decay(k, z, depth):
    """f(z) of a linear wave's potential and f'(z)/f(z): e^{kz} (k), or cosh(k(z + h))/cosh(kh) (k tanh k(z + h))."""
    if math.isinf(depth) or k * depth > DEEP_KH:
        return math.exp(k * z), k
    return math.cosh(k * (z + depth)) / math.cosh(k * depth), k * math.tanh(k * (z + depth))


@hot()
def stokes_decay(k, z, depth):
    """Depth factor of the Stokes drift, U_s = a²ωk · this: e^{2kz}, or cosh 2k(z + h) / (2 sinh² kh)."""
    if math.isinf(depth) or k * depth > DEEP_KH:
        return math.exp(2.0 * k * z)
    return math.cosh(2.0 * k * (z + depth)) / (2.0 * math.sinh(k * depth) ** 2)


@hot()
def solve_spd4(a, rhs, out):
    """Solve a · out = rhs for a symmetric positive-definite (4, 4) ``a`` (Cholesky; ``a`` is overwritten)."""
    for j in range(4):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        a[j, j] = math.sqrt(max(d, 1e-300))
        for i in range(j + 1, 4):
            v = a[i, j]
            for k in range(j):
                v -= a[i, k] * a[j, k]
            a[i, j] = v / a[j, j]
    for i in range(4):
        v = rhs[i]
        for k in range(i):
            v -= a[i, k] * out[k]
        out[i] = v / a[i, i]
    for i in range(3, -1, -1):
        v = out[i]
        for k in range(i + 1, 4):
            v -= a[k, i] * out[k]
        out[i] = v / a[i, i]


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
def slope_bracket(ax, v):
    """:func:`bracket` and the upper node's weight's slope dt/dv (0 where the weight is clamped, or one node).

    On a node the cell below it is taken (its slope); :func:`cell_bounds` gives the span where both hold.
    """
    n = ax.shape[0]
    if n == 1:
        return 0, 0, 0.0, 0.0
    i = 0
    while i < n - 2 and v > ax[i + 1]:
        i += 1
    t = (v - ax[i]) / (ax[i + 1] - ax[i])
    g = 1.0 / (ax[i + 1] - ax[i])
    if t < 0.0:
        return i, i + 1, 0.0, 0.0
    if t > 1.0:
        return i, i + 1, 1.0, 0.0
    return i, i + 1, t, g


@hot()
def stokes_slope(k, z, depth):
    """d/dz of √(Stokes drift's depth factor) over itself: k, or k tanh 2k(z + h) (:func:`stokes_decay`)."""
    if math.isinf(depth) or k * depth > DEEP_KH:
        return k
    return k * math.tanh(2.0 * k * (z + depth))


@hot()
def _span(ax, v, lo, hi):
    """The span [lo, hi] narrowed to the cell of ``ax`` around v (the whole line for an axis of one node)."""
    n = ax.shape[0]
    if n == 1:
        return lo, hi
    if v < ax[0]:  # clamped: the weights hold beyond the axis' ends
        return lo, min(hi, ax[0])
    if v > ax[-1]:
        return max(lo, ax[-1]), hi
    i0, i1, _, _ = slope_bracket(ax, v)
    return max(lo, ax[i0]), min(hi, ax[i1])


BOX_MARGIN_M = 0.02
"""How far past its cell's planes the loads' gradient is still followed, m: a vehicle holding station on a plane
then does not refresh at every crossing, and what the kink leaves is first order in 2 cm (as a load held for 2 cm)."""


@hot()
def cell_bounds(m, p, out):
    """Into out (6,): the box (x lo, hi, y lo, hi, z lo, hi) around p where the loads are one smooth function of p.

    The table's cell around p (above its top layer, up to the surface: that layer held) cut by the planes of the
    hull's waterplane box, where the phase of the scattered and radiated waves bends (the nearest hull point
    stops moving), widened by :data:`BOX_MARGIN_M`, but not beyond the table's ends (and ``z_hold``) by more.
    Within it the loads' gradient at the last refresh (:func:`refresh_loads`) carries them along.
    """
    h0, h1 = m.hull[0], m.hull[1]
    lo, hi = (-math.inf, -h0) if p[0] < -h0 else ((h0, math.inf) if p[0] > h0 else (-h0, h0))
    out[0], out[1] = _span(m.xs, p[0], lo, hi)
    lo, hi = (-math.inf, -h1) if p[1] < -h1 else ((h1, math.inf) if p[1] > h1 else (-h1, h1))
    out[2], out[3] = _span(m.ys, p[1], lo, hi)
    if m.zs.shape[0] > 1 and p[2] > m.zs[-1]:
        out[4], out[5] = m.zs[-1], math.inf
    else:
        out[4], out[5] = _span(m.zs, p[2], -math.inf, math.inf)
    for a in range(3):
        out[2 * a] -= BOX_MARGIN_M
        out[2 * a + 1] += BOX_MARGIN_M
    # but not more than that past the table's ends (nor above z_hold): a look-up there finds it has left the table
    for a, ax in ((0, m.xs), (1, m.ys), (2, m.zs)):
        if ax.shape[0] > 1:
            out[2 * a] = max(out[2 * a], ax[0] - BOX_MARGIN_M)
            out[2 * a + 1] = min(out[2 * a + 1], (ax[-1] if a < 2 else max(ax[-1], m.z_hold)) + BOX_MARGIN_M)


@hot(fastmath=True)
def _cell_sums(tab, i0, i1, j0, j1, k0, k1, tx, gx, ty, gy, tz, gz, wa, row, n0, n1):
    """Trilinear interpolation of the complex table ``tab`` (nx, ny, nz, nc, 6) in its cell and its slopes.

    Over the floats n0 … n1 − 1 of a node's (nc, 6) complex block (re, im interleaved): the value into wa[row], its
    slopes along x, y, z into wa[row + 1 … row + 3], for the weights t and slopes g along each axis
    (:func:`slope_bracket`); z first, then y, then x, in registers, so the loop vectorises.
    """
    e000 = tab[i0, j0, k0].reshape(-1).view(np.float64)
    e001 = tab[i0, j0, k1].reshape(-1).view(np.float64)
    e010 = tab[i0, j1, k0].reshape(-1).view(np.float64)
    e011 = tab[i0, j1, k1].reshape(-1).view(np.float64)
    e100 = tab[i1, j0, k0].reshape(-1).view(np.float64)
    e101 = tab[i1, j0, k1].reshape(-1).view(np.float64)
    e110 = tab[i1, j1, k0].reshape(-1).view(np.float64)
    e111 = tab[i1, j1, k1].reshape(-1).view(np.float64)
    r0, r1, r2, r3 = wa[row], wa[row + 1], wa[row + 2], wa[row + 3]
    for i in range(n0, n1):
        a = e001[i] - e000[i]
        v00, z00 = e000[i] + tz * a, gz * a
        a = e011[i] - e010[i]
        v01, z01 = e010[i] + tz * a, gz * a
        a = e101[i] - e100[i]
        v10, z10 = e100[i] + tz * a, gz * a
        a = e111[i] - e110[i]
        v11, z11 = e110[i] + tz * a, gz * a
        a, b = v01 - v00, v11 - v10
        v0, y0, w0 = v00 + ty * a, gy * a, z00 + ty * (z01 - z00)
        v1, y1, w1 = v10 + ty * b, gy * b, z10 + ty * (z11 - z10)
        a = v1 - v0
        r0[i] = v0 + tx * a
        r1[i] = gx * a
        r2[i] = y0 + tx * (y1 - y0)
        r3[i] = w0 + tx * (w1 - w0)


@hot(fastmath=True)
def refresh_loads(m, s, b, p, wc, wa):
    """Interpolate the wave loads and their gradient at the slow position p into simulation b's cache.

    Per component, relative to the incident wave at p: the ship's scattered and outgoing load envelopes
    (trilinear) with their phases put back (the scattered wave's from the nearest hull point, and e^{−ikd}), plus
    the AUH-alone load (linear in depth), times the waves' depth decay f(z) (xt), and the gradient of all that
    along p (xg); the square root of each component's Stokes drift per m² (sd) and the mean drift f(z)² dre (dr),
    with their slopes in depth (sdg, drg); ``ref`` = p and the box where the gradient holds (``cell``,
    :func:`cell_bounds`). Between refreshes the kernel carries the loads along the gradient (:func:`follow`), so
    they change smoothly with the vehicle's position (each jump of the loads would kick the seakeeping layer's free
    translation) and are refreshed only every ``refresh_m`` or on leaving the box. False if p is outside the table.
    Work arrays: ``wc`` (2, nc) complex, ``wa`` (8, 12 nc).
    """
    if not inside(m, p, 1e-6):
        return False
    i0, i1, tx, gx = slope_bracket(m.xs, p[0])
    j0, j1, ty, gy = slope_bracket(m.ys, p[1])
    k0, k1, tz, gz = slope_bracket(m.zs, min(p[2], m.zs[-1]))
    if p[2] > m.zs[-1]:
        gz = 0.0  # above the top layer: held
    xt, xg, sd = s.xt[b], s.xg[b], s.sd[b]
    # phases of the scattered and the radiated waves relative to the incident one at p, and their gradients
    xh = min(max(p[0], -m.hull[0]), m.hull[0])
    yh = min(max(p[1], -m.hull[1]), m.hull[1])
    ddx, ddy = p[0] - xh, p[1] - yh
    dist = math.hypot(ddx, ddy)
    ux, uy = (ddx / dist, ddy / dist) if dist > 0.0 else (0.0, 0.0)  # ∇d
    ex, ey = (1.0 if ddx != 0.0 else 0.0), (1.0 if ddy != 0.0 else 0.0)  # the nearest hull point held along x, y
    c0, c1 = s.active[b, 0], s.active[b, 1]
    rs, ro = wc[0], wc[1]
    for c in range(c0, c1):
        kc = m.k[c]
        a_s = kc * (ddx * m.cos_b[c] + ddy * m.sin_b[c]) - kc * dist
        a_o = kc * (p[0] * m.cos_b[c] + p[1] * m.sin_b[c]) - kc * dist
        rs[c] = complex(math.cos(a_s), math.sin(a_s))
        ro[c] = complex(math.cos(a_o), math.sin(a_o))
    # the envelopes and their slopes along x, y, z, trilinear over the cell (scattered: rows 0–3 of wa, outgoing: 4–7;
    # past the multibody grid the scattered envelope is zero)
    n0, n1 = 12 * c0, 12 * c1
    _cell_sums(m.env_s, i0, i1, j0, j1, k0, k1, tx, gx, ty, gy, tz, gz, wa, 0, n0, n1)
    _cell_sums(m.env_o, i0, i1, j0, j1, k0, k1, tx, gx, ty, gy, tz, gz, wa, 4, n0, n1)
    has_drift = m.drift.shape[0] > 0
    for c in range(c0, c1):
        kc, cb, sb = m.k[c], m.cos_b[c], m.sin_b[c]
        f, q = depth_decay(kc, p[2], m.depth)  # the wave's depth decay at p, divided out of the table
        r_s, r_o = rs[c], ro[c]
        f_s, f_o = f * r_s, f * r_o
        # i ∇a of the scattered and the outgoing phases (x, y): their slopes enter as i ∇a S
        js_x, js_y = 1j * (kc * (ex * cb - ux)), 1j * (kc * (ey * sb - uy))
        jo_x, jo_y = 1j * (kc * (cb - ux)), 1j * (kc * (sb - uy))
        for d in range(6):
            i = 12 * c + 2 * d
            e_s, e_o = complex(wa[0, i], wa[0, i + 1]), complex(wa[4, i], wa[4, i + 1])
            inc0, inc1 = m.env_inc[k0, c, d], m.env_inc[k1, c, d]
            tot = r_s * e_s + r_o * e_o + inc0 + tz * (inc1 - inc0)
            xt[d, c] = f * tot
            xg[0, d, c] = (f_s * (complex(wa[1, i], wa[1, i + 1]) + js_x * e_s)
                           + f_o * (complex(wa[5, i], wa[5, i + 1]) + jo_x * e_o))
            xg[1, d, c] = (f_s * (complex(wa[2, i], wa[2, i + 1]) + js_y * e_s)
                           + f_o * (complex(wa[6, i], wa[6, i + 1]) + jo_y * e_o))
            xg[2, d, c] = (f_s * complex(wa[3, i], wa[3, i + 1]) + f_o * complex(wa[7, i], wa[7, i + 1])
                           + f * (gz * (inc1 - inc0) + q * tot))
        sd[c] = math.sqrt(m.omega[c] * kc * stokes_decay(kc, p[2], m.depth))
        s.sdg[b, c] = sd[c] * stokes_slope(kc, p[2], m.depth)
        if has_drift:
            for d in range(6):
                s.dr[b, d, c] = f * f * s.dre[b, c, d]
                s.drg[b, d, c] = 2.0 * q * s.dr[b, d, c]
    first = math.isnan(s.fol[b, 0])  # the loads' point stays where it is: set back to p, the loads would jump
    for d in range(3):  # by their gradient times its 1 cm of play
        s.ref[b, d] = p[d]
        if first:
            s.fol[b, d] = p[d]
    cell_bounds(m, p, s.cell[b])
    return True


@hot(fastmath=True)
def follow(s, b, dx, dy, dz, xr, xi, dr, sd, c0, nc):
    """Simulation b's loads at ref + (dx, dy, dz) along their gradient, into the wave pass's (6, ≥ nc) arrays and sd.

    First order in the move from the last refresh (:func:`refresh_loads`); its error is second order: ≈ ½ (2k d)² of
    a load at distance d for the ship's waves (0.7 % at 3.4 rad/s and 5 cm), against k d for a load held.
    """
    for d in range(6):  # over the components, contiguous: the loops vectorise
        x0, g0, g1, g2 = s.xt[b, d], s.xg[b, 0, d], s.xg[b, 1, d], s.xg[b, 2, d]
        d0, d1, o_r, o_i, o_d = s.dr[b, d], s.drg[b, d], xr[d], xi[d], dr[d]
        for c in range(nc):
            cc = c0 + c
            o_r[c] = x0[cc].real + g0[cc].real * dx + g1[cc].real * dy + g2[cc].real * dz
            o_i[c] = x0[cc].imag + g0[cc].imag * dx + g1[cc].imag * dy + g2[cc].imag * dz
            o_d[c] = d0[cc] + d1[cc] * dz
    for c in range(nc):
        sd[c] = s.sd[b, c0 + c] + s.sdg[b, c0 + c] * dz


@hot()
def refresh(m, s, b, p, wc, wa, wi):
    """Both refreshes at p (:func:`refresh_radiation`, then :func:`refresh_loads`); False if p is outside the table.

    ``wc`` (2, nc) complex, ``wa`` (8, 12 nc) and ``wi`` (6, 12): work arrays.
    """
    if not refresh_radiation(m, s, b, p, wi):
        return False
    return refresh_loads(m, s, b, p, wc, wa)
