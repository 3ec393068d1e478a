"""The step's forcing sums of the two-layer kernel (:mod:`hydro.sim.kernel`): the wave pass and the memory force.

Both run at every physics step for every simulation, on arrays the kernel carves from its work arrays; both are
compiled without reference counting (:mod:`hydro.sim.jit`).
"""

from __future__ import annotations

from hydro.sim.jit import hot

N_WAVE = 26
"""Sums of one wave pass: load at mid-step (6); W = Σ s_c Q_c and V = Σ s_c (cos β_c, sin β_c) Q_c (complex,
2 + 4), s_c² the Stokes drift of component c per m² of amplitude: U(t) = Re(W̄ V) is Newman's slowly varying
drift, with mean Σ a_c² s_c² e_c; D = Σ T_c Q_c (complex, 6 × 2) and P = Σ Q_c (complex, 2), T_c the mean drift
load per m² of component c: F(t) = Re(D P̄) is Newman's slowly varying drift load, with mean Σ a_c² T_c
(:data:`DRIFT`)."""
DRIFT = 12
"""Where D starts in the wave pass's sums (then P at DRIFT + 12)."""


@hot(fastmath=True)
def wave_pass(xr, xi, sd, dr, drift, cb, sb, pr, pi, hr, hi, fr, fi, kx, ky, dx, dy, mr, mi, out):
    """One sweep over the components: the step's sums (:data:`N_WAVE`) into ``out``; phasors to the step's end.

    ``xr``/``xi`` (6, nc): load per unit phasor, real and imaginary; ``sd`` (nc,): √(Stokes drift per m²); ``dr``
    (6, nc): mean drift load per m² (summed only if ``drift``); ``cb``, ``sb``: heading cosines and sines; ``mr``,
    ``mi`` (nc,): work arrays (the mid-step phasors). The phasor of a component turns by e^{iω dt} in time and by
    e^{iδ}, δ = −k(cos β Δx + sin β Δy), along the slow path; e^{iδ} is taken by its Taylor series (|δ| ≪ 1: 2nd
    order at mid-step, 3rd at the end).
    """
    nc = pr.shape[0]
    for c in range(nc):
        dl = -(kx[c] * dx + ky[c] * dy)
        h = 0.5 * dl
        er, ei = 1.0 - 0.5 * h * h, h
        br = hr[c] * er - hi[c] * ei
        bi = hr[c] * ei + hi[c] * er
        p_r, p_i = pr[c], pi[c]
        mr[c] = p_r * br - p_i * bi
        mi[c] = p_r * bi + p_i * br
        er, ei = 1.0 - 0.5 * dl * dl, dl - dl * dl * dl / 6.0
        br = fr[c] * er - fi[c] * ei
        bi = fr[c] * ei + fi[c] * er
        pr[c] = p_r * br - p_i * bi
        pi[c] = p_r * bi + p_i * br
    # the sums in scalar accumulators, over rows of their own: the loops vectorise (an accumulator in ``out``, which
    # the loop above writes next to, kept this one from it: 14 ns a component against 3)
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = s8 = s9 = s10 = s11 = 0.0
    x0r, x1r, x2r, x3r, x4r, x5r = xr[0], xr[1], xr[2], xr[3], xr[4], xr[5]
    x0i, x1i, x2i, x3i, x4i, x5i = xi[0], xi[1], xi[2], xi[3], xi[4], xi[5]
    for c in range(nc):
        qr, qi = mr[c], mi[c]
        s0 += x0r[c] * qr - x0i[c] * qi
        s1 += x1r[c] * qr - x1i[c] * qi
        s2 += x2r[c] * qr - x2i[c] * qi
        s3 += x3r[c] * qr - x3i[c] * qi
        s4 += x4r[c] * qr - x4i[c] * qi
        s5 += x5r[c] * qr - x5i[c] * qi
        wr, wi = sd[c] * qr, sd[c] * qi
        s6 += wr
        s7 += wi
        s8 += cb[c] * wr
        s9 += cb[c] * wi
        s10 += sb[c] * wr
        s11 += sb[c] * wi
    out[0], out[1], out[2], out[3], out[4], out[5] = s0, s1, s2, s3, s4, s5
    out[6], out[7], out[8], out[9], out[10], out[11] = s6, s7, s8, s9, s10, s11
    for d in range(DRIFT, N_WAVE):
        out[d] = 0.0
    if drift:
        d0r = d0i = d1r = d1i = d2r = d2i = d3r = d3i = d4r = d4i = d5r = d5i = pr_ = pi_ = 0.0
        r0, r1, r2, r3, r4, r5 = dr[0], dr[1], dr[2], dr[3], dr[4], dr[5]
        for c in range(nc):
            qr, qi = mr[c], mi[c]
            d0r += r0[c] * qr
            d0i += r0[c] * qi
            d1r += r1[c] * qr
            d1i += r1[c] * qi
            d2r += r2[c] * qr
            d2i += r2[c] * qi
            d3r += r3[c] * qr
            d3i += r3[c] * qi
            d4r += r4[c] * qr
            d4i += r4[c] * qi
            d5r += r5[c] * qr
            d5i += r5[c] * qi
            pr_ += qr
            pi_ += qi
        out[DRIFT], out[DRIFT + 1], out[DRIFT + 2], out[DRIFT + 3] = d0r, d0i, d1r, d1i
        out[DRIFT + 4], out[DRIFT + 5], out[DRIFT + 6], out[DRIFT + 7] = d2r, d2i, d3r, d3i
        out[DRIFT + 8], out[DRIFT + 9], out[DRIFT + 10], out[DRIFT + 11] = d4r, d4i, d5r, d5i
        out[DRIFT + 12], out[DRIFT + 13] = pr_, pi_


@hot(fastmath=True)
def memory_force(y, r0, nj, a_r, a_i, b_r, b_i, c_r, c_i, ratio, u, acc, cr, xw, out):
    """The memory force (6, ship axes) of the radiation states propagated to a stage of the step, into ``out``.

    Per pole j and DOF e, z' = A_j z + B_j ξ̇₀ + C_j ξ̈₀ (z = x_c + i x_s the states at the step's start, ``u`` = ξ̇₀,
    ``acc`` = ξ̈₀: the exact propagation for ξ̇ linear over the stage), then μ = Σ_j C_j (Re z' − (σ_j/ω_j) Im z').
    ``r0``: the index in y of the first radiation state; ``xw`` (6J): work array.
    """
    n6 = 6 * nj
    for j in range(nj):
        for e in range(6):
            ic = r0 + 6 * j + e
            zr, zi = y[ic], y[ic + n6]
            xc = a_r[j] * zr - a_i[j] * zi + b_r[j] * u[e] + c_r[j] * acc[e]
            xs = a_r[j] * zi + a_i[j] * zr + b_i[j] * u[e] + c_i[j] * acc[e]
            xw[6 * j + e] = xc - ratio[j] * xs
    for d in range(6):
        sm = 0.0
        for i in range(n6):
            sm += cr[d, i] * xw[i]
        out[d] = sm
