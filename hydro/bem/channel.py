"""A body between the parallel side walls of a wave flume: the walls by the method of images (no Capytaine here).

The flume's walls are the planes x = ±W/2 (the body's frame, the body centred between them; the waves run along y,
parallel to the walls, so the incident wave already satisfies the walls' no-flux condition). Reflected in both
walls again and again, a source at ξ = (ξx, ξy, ξz) has images at

    ξ⁽ⁿ⁾ = (nW + (−1)ⁿ ξx, ξy, ξz),  n = ±1, ±2, …

and the channel's Green function is G_c(x, ξ) = Σₙ G(x, ξ⁽ⁿ⁾), which has ∂G_c/∂x = 0 on both walls. Far from the
body (|n|W ≫ its size and ≫ the water depth h) only the propagating mode of the finite-depth Green function is
left (the evanescent ones decay as e^{−k₁R}, k₁ > π/(2h)): in Capytaine's normalisation and e^{−iωt} convention,

    G_w(x, ξ) = −(i/2) C₀ cosh k₀(z + h) cosh k₀(ζ + h) H₀⁽¹⁾(k₀R),  C₀ = (k₀² − K²) / ((k₀² − K²)h + K),

(in deep water −(i/2) k e^{k(z+ζ)} H₀⁽¹⁾(kR), whose neglected non-wave part falls as R⁻³),

K = ω²/g = k₀ tanh k₀h, R the horizontal distance (John's series; checked against Capytaine's own Green function in
tests/hydro/bem/test_channel.py). The images are summed in three tiers (:func:`image_tiers`): the nearest by
Capytaine on mirrored meshes (:mod:`hydro.bem.flume`), the next as point sources of G_w at the panel centroids
(:func:`point_images`), and the rest in the far form of H₀⁽¹⁾ to first order in 1/(nW) (:func:`tail_images`), whose
sums over n,
Σ zⁿ n^{−s} with |z| = 1, converge only conditionally: they are summed to :data:`TAIL_TERMS` terms with the
remainder of the first Euler transform. They diverge where zⁿ stays in phase, kW = 2πm (even n) or kW = πm (odd
and even separately, cancelling for a body symmetric about the channel's axis): the cross-flume modes, where
potential flow in a channel has no finite answer.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import hankel1

TAIL_TERMS = 200_000
"""Terms of the far images' sums summed explicitly (the remainder past them is ~1e-8 of the first term)."""
MODE_GUARD = 0.02
"""How close (rad) k₀W may come to a multiple of π before :func:`check_off_mode` refuses it."""
POINT_DEPTHS, POINT_SIZES = 2.0, 4.0
"""The point-source images lie at least this many water depths (the evanescent modes' reach) and body sizes (the
panels' spread) away: the nearer ones are solved with the full Green function (:func:`image_tiers`)."""


def cross_mode(k0: float, width_m: float) -> int:
    """The cross-flume mode m ≥ 1 whose k₀W = mπ lies within :data:`MODE_GUARD` of this wavenumber's, else 0."""
    theta = k0 * width_m
    m = round(theta / math.pi)
    return m if m >= 1 and abs(theta - m * math.pi) < MODE_GUARD else 0


def check_off_mode(k0: float, width_m: float) -> None:
    """Refuse a wavenumber at a cross-flume mode (:func:`cross_mode`)."""
    m = cross_mode(k0, width_m)
    theta = k0 * width_m
    if m:
        raise ValueError(f"k0 W = {theta:.4f} rad lies at the cross-flume mode {m} (k0 W = {m}π); potential flow in a "
                         f"channel has no finite answer there; allowed: |k0 W − mπ| ≥ {MODE_GUARD} rad")


def mode_coefficient(k0: float, depth_m: float) -> float:
    """c₀ with C₀ cosh k₀(z + h) cosh k₀(ζ + h) = c₀ f(z) f(ζ) (:func:`vertical`), 1/m: k₀ in deep water.

    C₀ = (k₀² − K²)/((k₀² − K²)h + K), K = k₀ tanh k₀h; written with e = e^{−2k₀h} so that it holds at any depth
    (k₀² − K² = 4k₀² e/(1 + e)² underflows in deep water, where cosh k₀h overflows).
    """
    e = math.exp(-2.0 * k0 * depth_m) if math.isfinite(depth_m) else 0.0
    h_term = 4.0 * k0 * k0 * e * depth_m / (1.0 + e) ** 2 if e > 0.0 else 0.0
    return k0 * k0 / ((1.0 + e) ** 2 * (h_term + k0 * (1.0 - e) / (1.0 + e)))


def vertical(k0: float, depth_m: float, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f(z) = e^{k₀z}(1 + e^{−2k₀(z + h)}) ∝ cosh k₀(z + h), and f′/f = k₀ tanh k₀(z + h) (z up, surface at 0)."""
    if not math.isfinite(depth_m):
        return np.exp(k0 * z), np.full_like(z, k0)
    tail = np.exp(-2.0 * k0 * (z + depth_m))
    return np.exp(k0 * z) * (1.0 + tail), k0 * (1.0 - tail) / (1.0 + tail)


def image_x(n: int, xi_x: np.ndarray, width_m: float) -> np.ndarray:
    """The x of the n-th image of sources at x = ``xi_x``: nW + (−1)ⁿ ξx."""
    return n * width_m + (1 - 2 * (abs(n) % 2)) * xi_x


def point_images(points: np.ndarray, normals: np.ndarray, centres: np.ndarray, areas: np.ndarray, ns: list[int],
                 k0: float, depth_m: float, width_m: float, c0: float) -> tuple[np.ndarray, np.ndarray]:
    """S and K (adjoint double layer, ∇ₓG·n at the field points) of the images ``ns`` as point sources of G_w.

    ``points``, ``normals`` (n_f, 3): field points and their normals; ``centres``, ``areas``: the source panels'
    centroids (n_s, 3) and areas (n_s,). Valid where |n|W is several depths and body sizes (:func:`image_tiers`).
    """
    cz_f, dz_f = vertical(k0, depth_m, points[:, 2])
    cz_s = vertical(k0, depth_m, centres[:, 2])[0] * areas
    s = np.zeros((len(points), len(centres)), dtype=complex)
    kx = np.zeros_like(s)
    dy = centres[None, :, 1] - points[:, None, 1]
    for n in ns:
        dx = image_x(n, centres[:, 0], width_m)[None, :] - points[:, None, 0]
        r = np.hypot(dx, dy)
        h0, h1 = hankel1(0, k0 * r), hankel1(1, k0 * r)
        s += h0
        # ∇ₓ H₀(k₀R) = −k₀ H₁(k₀R) (x − ξ)/R = k₀ H₁ (ξ − x)/R, horizontally
        kx += k0 * h1 * (dx * normals[:, None, 0] + dy * normals[:, None, 1]) / r
        kx += h0 * dz_f[:, None] * normals[:, None, 2]
    pre = -0.5j * c0
    s_out = pre * cz_f[:, None] * cz_s[None, :] * s
    k_out = pre * cz_f[:, None] * cz_s[None, :] * kx
    return s_out, k_out


def _tail_sum(z: complex, s: float, start: int, step: int) -> complex:
    """Σ over n = start, start + step, … of zⁿ n^{−s} (|z| = 1, z^step ≠ 1): to TAIL_TERMS, then Euler's rest."""
    n = start + step * np.arange(TAIL_TERMS, dtype=float)
    zn = np.exp(1j * np.angle(z) * n)
    total = complex(np.sum(zn * n ** (-s)))
    nxt = n[-1] + step  # the rest Σ_{m≥0} z^{N + m·step} f(N + m·step) ≈ z^N f(N)/(1 − z^step)
    return total + complex(np.exp(1j * np.angle(z) * nxt) * nxt ** (-s) / (1.0 - z ** step))


def tail_images(points: np.ndarray, normals: np.ndarray, centres: np.ndarray, areas: np.ndarray, n_from: int,
                k0: float, depth_m: float, width_m: float, c0: float) -> tuple[np.ndarray, np.ndarray]:
    """S and K of every image with |n| ≥ ``n_from``, G_w expanded in 1/(|n|W) to first order.

    With R = |n|W + δ + Δy²/(2|n|W), δ = ±((−1)ⁿξx − x) (images at ±x), H₀⁽¹⁾(k₀R) ≈ √(2/(πk₀|n|W)) e^{−iπ/4} zⁿ
    e^{ik₀δ} (1 + Q/(|n|W)), z = e^{ik₀W}, Q = −i/(8k₀) − δ/2 + ik₀Δy²/2; the sums over n are Σ zⁿ n^{−1/2} and
    Σ zⁿ n^{−3/2} over even and odd n. What is left is of order (body size/|n|W)² and (k₀ Δy²/(2|n|W))² per term
    (the second the larger for long bodies in short waves: 5 % of the tail at n = 9 for Δy = 2 m and k₀ = 3; for
    the 1 m AUH about 1e-3 of it).
    """
    check_off_mode(k0, width_m)
    z = complex(np.exp(1j * k0 * width_m))
    amp = math.sqrt(2.0 / (math.pi * k0 * width_m)) * complex(np.exp(-0.25j * math.pi))
    t0, t1 = {}, {}
    for parity in (0, 1):  # even and odd n (the odd images are mirrored: (−1)ⁿ ξx = −ξx)
        start = n_from + ((n_from + parity) % 2)
        t0[parity] = amp * _tail_sum(z, 0.5, start, 2)
        t1[parity] = amp * _tail_sum(z, 1.5, start, 2) / width_m
    cz_f, dz_f = vertical(k0, depth_m, points[:, 2])
    cz_s = vertical(k0, depth_m, centres[:, 2])[0] * areas
    base = (-0.5j * c0) * cz_f[:, None] * cz_s[None, :]
    x_f, y_f = points[:, None, 0], points[:, None, 1]
    dy = centres[None, :, 1] - y_f
    nx, ny, nz = normals[:, None, 0], normals[:, None, 1], normals[:, None, 2]
    s = np.zeros((len(points), len(centres)), dtype=complex)
    kk = np.zeros_like(s)
    for side in (1, -1):  # images at x > 0 and at x < 0
        grad0 = -side * 1j * k0 * nx + dz_f[:, None] * nz
        for parity, sign in ((0, 1.0), (1, -1.0)):
            delta = side * (sign * centres[None, :, 0] - x_f)
            q = -1j / (8.0 * k0) - 0.5 * delta + 0.5j * k0 * dy * dy
            phase = base * np.exp(1j * k0 * delta)
            val = t0[parity] + t1[parity] * q
            s += phase * val
            kk += phase * (grad0 * val + t1[parity] * (0.5 * side * nx - 1j * k0 * dy * ny))
    return s, kk


def image_tiers(width_m: float, depth_m: float, body_size_m: float, n_exact: int = 2, n_point: int = 8
                ) -> tuple[list[int], list[int], int]:
    """The images summed exactly (Capytaine), as point sources of G_w, and the first |n| of the far tail.

    ``n_exact``: the nearest images on each side solved with the full Green function (at least one; enough that
    the point-source images lie :data:`POINT_DEPTHS` depths and :data:`POINT_SIZES` body sizes away);
    ``n_point``: the last |n| taken as points.
    """
    if width_m <= body_size_m:
        raise ValueError(f"flume.width_m = {width_m}; allowed: wider than the body ({body_size_m} m)")
    need = POINT_SIZES * body_size_m
    if math.isfinite(depth_m):
        need = max(POINT_DEPTHS * depth_m, need)
    n_exact = max(int(n_exact), 1, math.ceil(need / width_m) - 1)
    n_point = max(int(n_point), n_exact)
    exact = [n for k in range(1, n_exact + 1) for n in (k, -k)]
    point = [n for k in range(n_exact + 1, n_point + 1) for n in (k, -k)]
    return exact, point, n_point + 1
