"""Mean second-order (drift) wave loads from the first-order flow: control surface, near field, and their use.

All in our e^{+iωt} convention (:mod:`hydro.conventions`), SI units, loads per square metre of wave amplitude.
A load vector is (F_x, F_y, F_z, M_x, M_y, M_z), the moment about the AUH's mean centre of gravity G.

**The quadratic form.** The first-order flow around the AUH is a sum of basis flows, φ = Σ_a z_a φ_a: the wave
(incident plus scattered, z_0 = 1, phase at the AUH's CG) and the AUH's own radiation per unit motion in
surge, sway, heave, roll and pitch (z_b = ξ_b). (A body of revolution yawing about its axis moves no water, and
potential flow cannot excite that yaw; it is left out.) Every mean second-order load is then a Hermitian form

    F̄ = Σ_ab z_a* Q_ab z_b = Q_00 + 2 Re Σ_b Q_0b ξ_b + ξᴴ Q_rr ξ,

so the database stores Q (per position, frequency and heading) and any motion RAO — inviscid, damped, the
simulator's — gives its drift load. A fixed AUH feels Q_00 alone.

**Control surface (what the database stores).** The mean force on the body equals the mean momentum flux
through any fixed closed surface S in the fluid that encloses it (and nothing else):

    F̄ = ∬_S ( ½ρ⟨|∇Φ|²⟩ n − ρ⟨∇Φ (∇Φ·n)⟩ ) dS,   M̄_c = ∬_S r × ( … ) dS   (n out of the enclosed body),

the second-order pressure −ρΦ_t⁽²⁾ has no mean at a fixed point, and hydrostatics give the buoyancy exactly.
(The tensor ½|u|²I − uuᵀ is divergence-free for a potential flow, so S can be any such surface: a test.) This
is the earth-frame mean load about the fixed point G, motions included. It is Chen's "middle-field" form of
Pinkster's pressure integral: the same quantity, without evaluating velocities on the body. That matters for
this hull: its knife-edge rim makes the body velocity singular, and the pressure integral of the AUH's
horizontal drift converged only to 0.49 → 0.77 of the far-field value from 200 to 3072 panels, where the
control surface is within 1 % on 1024 panels (docs/database.md).

**Near field (Pinkster).** :func:`near_field_qtf` integrates the pressure on the mean body surface,

    F̄ = ¼ρ ∬ |∇φ|² n dS + ½ρ Re ∬ (−iω X·∇φ*) n dS + ½ Re(α × F⁽¹⁾*)     (no waterline: it is submerged)

with X = ξ + α × r the motion of the surface and F⁽¹⁾ = iωρ∬φ n dS the first-order dynamic force; the
hydrostatic terms sum to zero for a closed submerged body. The first two terms are the body-axes mean load, the
third turns it into earth axes. Used to check the control surface on smooth bodies.

**Frames.** The simulator's slow layer works in body axes about the moving G; :func:`body_axes` converts
the control-surface load, F̄_b = F̄ − ⟨α × F⁽¹⁾⟩ and M̄_b = M̄_c − ⟨ξ × F⁽¹⁾⟩ − ⟨α × M⁽¹⁾⟩, with the first-order
dynamic load F⁽¹⁾, M⁽¹⁾ (excitation, ship coupling and radiation) from the first-order coefficients.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydro.bem.bodies import AUH
from hydro.bem.config import HydroConfig

MOTIONS = 5
"""Motion DOFs of the quadratic form: surge, sway, heave, roll, pitch (yaw moves no water)."""


class ControlSurface(NamedTuple):
    """Quadrature of a closed surface: points (n, 3) m, outward unit normals (n, 3), weights (n,) m²."""

    points: np.ndarray
    normals: np.ndarray
    weights: np.ndarray


def control_surface(center: np.ndarray, radius: float, half_height: float, n_polar: int, n_azimuth: int
                    ) -> ControlSurface:
    """A spheroid (semi-axes ``radius``, ``radius``, ``half_height`` in m) about ``center``, Gauss × trapezoid.

    Points lie on ``n_polar`` Gauss–Legendre nodes in μ = cos θ and ``n_azimuth`` equally spaced azimuths from 0,
    so a rotation by a multiple of 2π/n_azimuth about the vertical axis maps the point set onto itself.
    The surface element of x = (a sinθ cosφ, a sinθ sinφ, c cosθ) is a √(c²(1 − μ²) + a²μ²) dμ dφ.
    """
    if radius <= 0.0 or half_height <= 0.0:
        raise ValueError(f"control surface radius = {radius} m, half_height = {half_height} m; allowed: > 0")
    if n_polar < 2 or n_azimuth < 4:
        raise ValueError(f"control surface n_polar = {n_polar}, n_azimuth = {n_azimuth}; allowed: ≥ 2 and ≥ 4")
    mu, wmu = np.polynomial.legendre.leggauss(int(n_polar))
    phi = np.arange(int(n_azimuth)) * (2.0 * math.pi / n_azimuth)
    mm, pp = np.meshgrid(mu, phi, indexing="ij")
    st = np.sqrt(1.0 - mm**2)
    a, c = float(radius), float(half_height)
    pts = np.stack([a * st * np.cos(pp), a * st * np.sin(pp), c * mm], axis=-1).reshape(-1, 3)
    raw = np.stack([c * st * np.cos(pp), c * st * np.sin(pp), a * mm], axis=-1).reshape(-1, 3)
    jac = a * np.sqrt(c * c * (1.0 - mm**2) + a * a * mm**2)
    weights = (np.outer(wmu, np.full(len(phi), 2.0 * math.pi / n_azimuth)) * jac).ravel()
    return ControlSurface(pts + np.asarray(center, dtype=float), raw / np.linalg.norm(raw, axis=1)[:, None], weights)


def auh_control_surface(center: np.ndarray, radius: float, half_height: float, n_polar: int, n_azimuth: int,
                        body_radius: float, body_half_height: float, clearance: float,
                        water_depth: float = math.inf, hull_half_size: tuple[float, float, float] | None = None
                        ) -> ControlSurface:
    """The control surface about a submerged body of revolution centred at ``center`` (m), checked to lie in water.

    Its half-height is cut to keep ``clearance`` (m) below the free surface. Raises ``ValueError`` naming what it
    would cross (the body, the free surface, the sea floor at ``water_depth``, or the ship's hull, a box
    |x| ≤ L/2, |y| ≤ B/2, z ≥ −T given by ``hull_half_size`` = (L/2, B/2, T)).
    """
    center = np.asarray(center, dtype=float)
    if radius < body_radius + clearance:
        raise ValueError(f"drift.radius_m = {radius:g} m leaves less than drift.clearance_m = {clearance:g} m around "
                         f"the AUH's rim (radius {body_radius:g} m); allowed ≥ {body_radius + clearance:g} m")
    if half_height < body_half_height + clearance:
        raise ValueError(f"drift.half_height_m = {half_height:g} m leaves less than drift.clearance_m = "
                         f"{clearance:g} m above and below the AUH (half-height {body_half_height:g} m); allowed ≥ "
                         f"{body_half_height + clearance:g} m")
    c = min(float(half_height), -float(center[2]) - clearance)
    if c < body_half_height + clearance:
        raise ValueError(f"the AUH's centre at z = {center[2]:g} m is too close to the free surface for a drift "
                         f"control surface with drift.clearance_m = {clearance:g} m; allowed: a centre deeper than "
                         f"{body_half_height + 2 * clearance:g} m")
    if math.isfinite(water_depth) and center[2] - c < -water_depth + clearance:
        raise ValueError(f"drift control surface about z = {center[2]:g} m reaches {center[2] - c:g} m, below the "
                         f"sea floor at {-water_depth:g} m less drift.clearance_m = {clearance:g} m")
    cs = control_surface(center, radius, c, n_polar, n_azimuth)
    if hull_half_size is not None:
        hx, hy, t = hull_half_size
        p = cs.points
        gap = np.sqrt(np.maximum(np.abs(p[:, 0]) - hx, 0.0) ** 2 + np.maximum(np.abs(p[:, 1]) - hy, 0.0) ** 2
                      + np.maximum(-t - p[:, 2], 0.0) ** 2)
        if gap.min() < clearance:
            raise ValueError(f"drift control surface about ({center[0]:g}, {center[1]:g}, {center[2]:g}) m comes "
                             f"{gap.min():.3f} m from the ship's hull; allowed ≥ drift.clearance_m = {clearance:g} m "
                             "(a smaller drift.radius_m / half_height_m, or move the position)")
    return cs


def surface_qtf(velocity: np.ndarray, cs: ControlSurface, about: np.ndarray, rho: float,
                right: np.ndarray | None = None) -> np.ndarray:
    """Mean-load form Q (6, na, nb) of basis flows from their velocities (na, n, 3) on a control surface.

    Q_ab = (ρ/4) ∬ [ (u_a*·u_b) n − u_b (u_a*·n) − u_a* (u_b·n) ] dS (force) and its moment about ``about``,
    so that F̄ = Σ_ab z_a* Q_ab z_b for the flow Σ_b z_b u_b (complex amplitudes, our convention); Hermitian
    in (a, b). With ``right`` (nb, n, 3) the block between the two sets of flows (a from ``velocity``, b from it).
    """
    ul = np.asarray(velocity, dtype=complex)
    ur = ul if right is None else np.asarray(right, dtype=complex)
    n, w = cs.normals, cs.weights
    r = cs.points - np.asarray(about, dtype=float)
    lc = np.conj(ul)
    dot = np.einsum("apk,bpk->abp", lc, ur)  # (u_a*·u_b)
    rn = np.einsum("bpk,pk->bp", ur, n)  # (u_b·n)
    lcn = np.einsum("apk,pk->ap", lc, n)  # (u_a*·n)
    # t_ab(p) = dot_ab n − u_b (u_a*·n) − u_a* (u_b·n)
    t = dot[..., None] * n[None, None] - lcn[:, None, :, None] * ur[None] - rn[None, :, :, None] * lc[:, None]
    force = 0.25 * rho * np.einsum("abpk,p->kab", t, w)
    moment = 0.25 * rho * np.einsum("abpk,p->kab", np.cross(r[None, None], t), w)
    return np.concatenate([force, moment], axis=0)


def rotated_fields(velocity: np.ndarray, n_polar: int, n_azimuth: int, steps: int) -> np.ndarray:
    """The flows (..., n, 3) on a :func:`control_surface` turned by ``steps`` × 2π/n_azimuth about its vertical axis.

    For an axisymmetric body the flow of a wave from heading Δ is its heading-0 flow turned by Δ: at the point
    of azimuth index j it is R(Δ) u₀ at index j − steps (the points are a polar × azimuth grid).
    """
    v = np.asarray(velocity)
    shape = v.shape
    grid = v.reshape(shape[:-2] + (n_polar, n_azimuth, 3))
    moved = np.roll(grid, steps, axis=-2)
    rot = rotation_about_z(2.0 * math.pi * steps / n_azimuth)[:3, :3]
    return np.asarray(np.einsum("ij,...j->...i", rot, moved).reshape(shape))


def near_field_qtf(centers: np.ndarray, normals: np.ndarray, areas: np.ndarray, potential: np.ndarray,
                   velocity: np.ndarray, omega: float, about: np.ndarray, rho: float, n_waves: int = 1
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Pinkster's pressure integral on the mean body surface as forms (body axes, earth axes), each (6, nb, nb).

    Parameters
    ----------
    centers, normals, areas : ndarray, shapes (n, 3), (n, 3), (n,)
        Panels of the body (normals out of the body, into the water).
    potential : ndarray of complex, shape (nb, n)
        Basis potentials on the panels: ``n_waves`` waves first, then the AUH's radiation per unit motion of each
        of the :data:`MOTIONS` DOFs (surge, sway, heave, roll, pitch about ``about``).
    velocity : ndarray of complex, shape (nb, n, 3)
        Their gradients on the panels.
    omega : float
        Frequency, rad/s.
    about : ndarray, shape (3,)
        The rotation centre and moment reference (the CG), m.
    rho : float
        Water density, kg/m³.
    n_waves : int
        How many leading basis flows are waves (they move no surface).
    """
    nb = potential.shape[0]
    r = centers - np.asarray(about, dtype=float)
    lever = np.cross(r, normals)
    arm = np.concatenate([normals, lever], axis=1) * areas[:, None]  # (n, 6): n dS and r × n dS
    g = np.asarray(velocity, dtype=complex)
    q1 = 0.25 * rho * np.einsum("apk,bpk,pi->iab", np.conj(g), g, arm)
    disp = np.zeros((nb, len(areas), 3))  # D_a: surface displacement per unit motion a (the wave moves nothing)
    rot = np.zeros((nb, 3))
    for m in range(min(nb - n_waves, MOTIONS)):
        if m < 3:
            disp[n_waves + m, :, m] = 1.0
        else:
            e = np.zeros(3)
            e[m - 3] = 1.0
            disp[n_waves + m] = np.cross(e, r)
            rot[n_waves + m] = e
    # ½ρ Re(−iω X·∇φ*) with X = Σ z_a D_a, ∇φ* = Σ z_b* ∇φ_b*: P_ba = ½ρ(−iω) ∬ (D_a·∇φ_b*) arm
    p2 = 0.5 * rho * (-1j * omega) * np.einsum("apk,bpk,pi->iba", disp, np.conj(g), arm)
    q2 = 0.5 * (p2 + np.conj(np.swapaxes(p2, 1, 2)))
    body = q1 + q2
    first = 1j * omega * rho * np.einsum("bp,pi->bi", np.asarray(potential, dtype=complex), arm)  # (nb, 6)
    p3 = np.zeros((6, nb, nb), dtype=complex)  # ½ α × F⁽¹⁾*: α = Σ z_a rot_a, F* = Σ z_b* conj(F_b)
    for a in range(nb):
        for b in range(nb):
            p3[:3, b, a] = 0.5 * np.cross(rot[a], np.conj(first[b, :3]))
            p3[3:, b, a] = 0.5 * np.cross(rot[a], np.conj(first[b, 3:]))
    q3 = 0.5 * (p3 + np.conj(np.swapaxes(p3, 1, 2)))
    return body, body + q3


def mean_load(q: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Σ_ab z_a* Q_ab z_b for forms ``q`` (..., 6, nb, nb) and amplitudes ``z`` (..., nb): loads (..., 6)."""
    z = np.asarray(z, dtype=complex)
    return np.real(np.einsum("...a,...iab,...b->...i", np.conj(z), q, z))


class DriftQTF(NamedTuple):
    """The mean-load form of the AUH at one position, frequency and heading, in blocks (earth axes, about G).

    With ξ the AUH's motion RAO (surge, sway, heave, roll, pitch; m/m and rad/m, phase relative to the incident
    wave at its CG): F̄ = ww + 2 Re(wr @ ξ) + Re(ξᴴ rr ξ) per m² of wave amplitude (:meth:`load`).
    """

    ww: np.ndarray
    """(6,) the fixed AUH's mean load, N/m² and N·m/m²."""
    wr: np.ndarray
    """(6, 5) complex wave–motion cross terms, N/m² per unit motion."""
    rr: np.ndarray
    """(6, 5, 5) complex Hermitian motion–motion terms."""

    def load(self, xi: np.ndarray) -> np.ndarray:
        """Mean load (6,) per m² of wave amplitude for the motion RAO ``xi`` ((5,) or (6,); yaw is ignored)."""
        x = np.asarray(xi, dtype=complex)[:MOTIONS]
        return (self.ww + 2.0 * np.real(self.wr @ x) + np.real(np.einsum("a,iab,b->i", np.conj(x), self.rr, x)))

    def full(self) -> np.ndarray:
        """The form as one Hermitian array (6, 6, 6) over (wave, surge, …, pitch)."""
        q = np.zeros((6, 1 + MOTIONS, 1 + MOTIONS), dtype=complex)
        q[:, 0, 0] = self.ww
        q[:, 0, 1:] = self.wr
        q[:, 1:, 0] = np.conj(self.wr)
        q[:, 1:, 1:] = self.rr
        return q

    @staticmethod
    def from_full(q: np.ndarray) -> DriftQTF:
        """Blocks of a full form (6, 6, 6)."""
        return DriftQTF(np.real(q[:, 0, 0]).copy(), q[:, 0, 1:].copy(), q[:, 1:, 1:].copy())


def rotation_about_z(theta: float) -> np.ndarray:
    """(6, 6) rotation of a load or motion vector by θ (rad) about the vertical axis (force and moment alike)."""
    c, s = math.cos(theta), math.sin(theta)
    r3 = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = r3
    return out


def rotate_qtf(q: DriftQTF, theta: float) -> DriftQTF:
    """The form of an axisymmetric body's wave turned by θ: loads and motions rotate together.

    In axes turned by θ the wave is the stored one: F = R F', ξ' = Rᵀξ, so Q(θ)_ab = R Q(0)_{a'b'} R_aa' R_bb'.
    """
    r6 = rotation_about_z(theta)
    rm = r6[:MOTIONS, :MOTIONS]
    rr = np.tensordot(r6, q.rr, axes=(1, 0))  # (6, M, M): the load index turned, then both motion indices
    return DriftQTF(r6 @ q.ww, r6 @ q.wr @ rm.T, rm[None] @ rr @ rm.T[None])


def body_axes(load_earth: np.ndarray, xi: np.ndarray, first_order: np.ndarray) -> np.ndarray:
    """Mean load in body axes about the moving G from the control-surface one (earth axes, about the mean G).

    Parameters
    ----------
    load_earth : ndarray, shape (..., 6)
        :meth:`DriftQTF.load`.
    xi : ndarray of complex, shape (..., 6)
        Motion RAO (translations of G in m/m, rotations in rad/m).
    first_order : ndarray of complex, shape (..., 6)
        The first-order dynamic load on the AUH per m of wave amplitude, about G: excitation + ship coupling
        + radiation (ω²A − iωB)ξ.

    Returns
    -------
    ndarray, shape (..., 6): F̄ − ½Re(α × F*), M̄ − ½Re(ξ × F*) − ½Re(α × M*).
    """
    x = np.asarray(xi, dtype=complex)
    f = np.asarray(first_order, dtype=complex)
    t, a = x[..., :3], x[..., 3:]
    force = load_earth[..., :3] - 0.5 * np.real(np.cross(a, np.conj(f[..., :3])))
    moment = (load_earth[..., 3:] - 0.5 * np.real(np.cross(t, np.conj(f[..., :3])))
              - 0.5 * np.real(np.cross(a, np.conj(f[..., 3:]))))
    return np.concatenate([force, moment], axis=-1)


def spectral_mean(omegas: np.ndarray, drift: np.ndarray, spectrum_m2s: np.ndarray) -> np.ndarray:
    """Mean load (…, 6) in a sea of spectrum S(ω) (m²·s): 2∫S(ω) D(ω) dω for drift coefficients D (n, …, 6).

    Each component of amplitude a_n = √(2SΔω) contributes a_n² D(ω_n); cross terms between different
    frequencies have no mean.
    """
    s = np.asarray(spectrum_m2s, dtype=float).reshape((-1,) + (1,) * (np.ndim(drift) - 1))
    return np.asarray(2.0 * np.trapezoid(s * np.asarray(drift, dtype=float), np.asarray(omegas, dtype=float), axis=0))


def with_ship_motion(blocks: dict[str, np.ndarray], xi_ship: np.ndarray, phase: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """A multibody piece's drift blocks with the ship moving on its RAO, the wave's phase moved to the AUH's CG.

    The wave the AUH meets is Ŵ = (W + Σ_s ξ_s S_s) / P: the incident wave scattered by both bodies plus the
    ship's radiation by its motion ξ_s, divided by the incident phase P at the AUH's CG. The form being
    conjugate-linear in its first slot, Q[Ŵ, Ŵ] = Q_WW + 2 Re Σ_s Q_WS ξ_s + ξᴴ Q_SS ξ and
    Q[Ŵ, A] = conj(1/P) (Q_WA + Σ_s ξ_s* Q_SA).

    Parameters
    ----------
    blocks : dict
        ``drift_ww`` (h, 6), ``drift_ws`` (h, 6, 6), ``drift_wa`` (h, 6, 5), ``drift_ss`` (6, 6, 6) and
        ``drift_sa`` (6, 6, 5) of :func:`hydro.bem.solve` near pieces (any leading axes before these).
    xi_ship : ndarray of complex, shape (..., h, 6)
        Ship RAO per heading, phase at the ship frame's origin.
    phase : ndarray of complex, shape (..., h)
        Incident phase e^{−ik(x cos β + y sin β)} at the AUH's CG.

    Returns
    -------
    ww (..., h, 6) real and wr (..., h, 6, 5) complex.
    """
    xi = np.asarray(xi_ship, dtype=complex)
    ww = (blocks["drift_ww"] + 2.0 * np.real(np.einsum("...his,...hs->...hi", blocks["drift_ws"], xi))
          + np.real(np.einsum("...hs,...ist,...ht->...hi", np.conj(xi), blocks["drift_ss"], xi)))
    wr = (blocks["drift_wa"] + np.einsum("...hs,...isb->...hib", np.conj(xi), blocks["drift_sa"]))
    return ww, wr * np.conj(1.0 / np.asarray(phase))[..., None, None]


def config_control_surface(cfg: HydroConfig, cg_s: tuple[float, float, float], near_ship: bool
                           ) -> ControlSurface:
    """The drift loads' control surface about the AUH with its CG at ``cg_s`` (m, ship frame), checked."""
    auh, dr = AUH(cfg.auh, cfg.water), cfg.drift
    hull = (0.5 * cfg.ship.length_m, 0.5 * cfg.ship.beam_m, cfg.ship.draft_m) if near_ship else None
    center = np.asarray(cg_s, dtype=float) + np.array([0.0, 0.0, auh.bg])
    return auh_control_surface(center, dr.radius_m, dr.half_height_m, dr.n_polar, dr.n_azimuth, auh.radius,
                               auh.half_height, dr.clearance_m, cfg.water.depth_m, hull)


def check_control_surfaces(cfg: HydroConfig) -> None:
    """Raise ``ValueError`` (naming it) if a drift control surface of ``cfg`` would leave the water."""
    for z in cfg.alone_z_m:
        config_control_surface(cfg, (0.0, 0.0, z), near_ship=False)
    for z in cfg.near_grid.z_m:
        config_control_surface(cfg, (0.0, 0.0, z), near_ship=False)
        for x in cfg.near_grid.x_m:
            for y in cfg.near_grid.y_m:
                config_control_surface(cfg, (x, y, z), near_ship=True)
