"""Geometry and mass properties of the AUH and of the host ship (no Capytaine here).

Frames: positions are in the ship frame ``_s`` (origin at the ship's CG on the waterline, x forward,
z up; the reference study's frame). The AUH's reference point, its body origin and rotation centre,
is its centre of gravity; its centre of buoyancy lies ``bg_m`` above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import integrate, optimize

from hydro.bem.config import AUHConfig, ShipConfig, WaterConfig

_SUPERELLIPSE_LENS_RANGE = (1.0, 2.0)
"""Exponents of the superellipse meridian |r/a|^p + |z/c|^p = 1 a lens may take: bi-cone (1) to spheroid (2)."""


def superellipse_volume(radius: float, half_height: float, p: float) -> float:
    """Volume (m³) of the solid of revolution with meridian |r/a|^p + |z/c|^p = 1.

    V = 2π a² c ∫₀¹ (1 − t^p)^{2/p} dt; p = 1 gives a bi-cone (2π a² c / 3), p = 2 a spheroid (4π a² c / 3).
    """
    val, _ = integrate.quad(lambda t: (1.0 - t**p) ** (2.0 / p), 0.0, 1.0, epsabs=1e-13, epsrel=1e-12)
    return 2.0 * math.pi * radius**2 * half_height * val


def disc_radius(z: np.ndarray | float, radius: float, half_height: float, rim: float) -> np.ndarray:
    """r(z) of the ``disc`` profile: flat top and bottom, a rim rounded with radius ``rim`` (≤ the half height)."""
    u = np.abs(np.asarray(z, dtype=float)) - (half_height - rim)  # height into the rounded part
    inside = np.sqrt(np.clip(rim * rim - u * u, 0.0, None))
    return np.where(u <= 0.0, radius, radius - rim + inside)


def disc_meridian(n: int, radius: float, half_height: float, rim: float) -> np.ndarray:
    """The n + 1 points (r, z) of the ``disc`` profile from the bottom's centre to the top's, even in arc length."""
    flat, side, arc = radius - rim, 2.0 * (half_height - rim), 0.5 * math.pi * rim
    total = 2.0 * flat + 2.0 * arc + side
    out = []
    for s in np.linspace(0.0, total, n + 1):
        if s <= flat:
            out.append((s, -half_height))
            continue
        s -= flat
        if s <= arc:  # the lower quarter round
            a = -0.5 * math.pi + s / rim
            out.append((flat + rim * math.cos(a), -half_height + rim + rim * math.sin(a)))
            continue
        s -= arc
        if s <= side:
            out.append((radius, -half_height + rim + s))
            continue
        s -= side
        if s <= arc:  # the upper quarter round
            a = s / rim
            out.append((flat + rim * math.cos(a), half_height - rim + rim * math.sin(a)))
            continue
        s -= arc
        out.append((max(flat - s, 0.0), half_height))
    pts = np.array(out)
    pts[0, 0] = pts[-1, 0] = 0.0
    return pts


@dataclass(frozen=True)
class AUH:
    """The AUH hull and its mass properties, derived from an :class:`AUHConfig`.

    The mass that moves with the hull is the vehicle's ``mass_kg`` plus the water inside its outer shape
    (``free_flooding_volume_m3``, :attr:`flood_volume`); the wave loads act on the outer shape, whose volume is
    :attr:`volume`.
    """

    cfg: AUHConfig
    water: WaterConfig

    @property
    def radius(self) -> float:
        """Hull radius in m."""
        return 0.5 * self.cfg.diameter_m

    @property
    def half_height(self) -> float:
        """Half the hull height in m."""
        return 0.5 * self.cfg.height_m

    @cached_property
    def exponent(self) -> float:
        """Superellipse exponent p of the meridian (1 = bi-cone, 2 = spheroid).

        For the ``lens`` profile it is derived so that ρV equals the mass (neutral buoyancy).
        """
        if self.cfg.profile == "ellipsoid":
            return 2.0
        if self.cfg.profile == "disc":
            raise ValueError("the 'disc' profile has no superellipse exponent (it is flat with a rounded rim)")
        target = self.mass / self.water.rho_kg_m3
        lo, hi = _SUPERELLIPSE_LENS_RANGE
        v_lo = superellipse_volume(self.radius, self.half_height, lo)
        v_hi = superellipse_volume(self.radius, self.half_height, hi)
        if not v_lo <= target <= v_hi:
            raise ValueError(
                f"auh.mass_kg = {self.cfg.mass_kg} needs a displaced volume {target:.4f} m³, but a lens of "
                f"diameter {self.cfg.diameter_m} m and height {self.cfg.height_m} m displaces between "
                f"{v_lo:.4f} m³ (bi-cone) and {v_hi:.4f} m³ (spheroid); allowed mass range "
                f"[{v_lo * self.water.rho_kg_m3:.1f}, {v_hi * self.water.rho_kg_m3:.1f}] kg")
        return float(optimize.brentq(
            lambda p: superellipse_volume(self.radius, self.half_height, p) - target, lo, hi, xtol=1e-12))

    @property
    def rim_radius(self) -> float:
        """The ``disc`` profile's rim radius in m."""
        return self.half_height if self.cfg.rim_radius_m is None else self.cfg.rim_radius_m

    @cached_property
    def outer_volume(self) -> float:
        """Volume of the outer shape in m³ (exact, from the profile)."""
        if self.cfg.profile == "disc":
            c, rim = self.half_height, self.rim_radius
            val, _ = integrate.quad(lambda z: float(disc_radius(z, self.radius, c, rim)) ** 2, 0.0, c,
                                    points=[c - rim], epsabs=1e-13, epsrel=1e-12)
            return 2.0 * math.pi * val
        return superellipse_volume(self.radius, self.half_height, self.exponent)

    @cached_property
    def flood_volume(self) -> float:
        """Water inside the outer shape that moves with the vehicle, m³ (:attr:`AUHConfig.free_flooding_volume_m3`)."""
        if self.cfg.free_flooding_volume_m3 is not None:
            return self.cfg.free_flooding_volume_m3
        if self.cfg.profile != "disc":
            return 0.0
        v = self.outer_volume - self.cfg.mass_kg / self.water.rho_kg_m3
        if v < 0.0:
            raise ValueError(f"auh.mass_kg = {self.cfg.mass_kg} is more than the disc's outer shape displaces "
                             f"({self.outer_volume * self.water.rho_kg_m3:.1f} kg): no free-flooding volume makes it "
                             "neutrally buoyant; give auh.free_flooding_volume_m3 and allow_net_buoyancy")
        return v

    @cached_property
    def volume(self) -> float:
        """Displaced volume in m³: the outer shape's (the water inside it included)."""
        v = self.outer_volume
        dm = abs(self.water.rho_kg_m3 * v - self.mass) / self.mass
        if dm > 0.01 and not self.cfg.allow_net_buoyancy:
            what = (f"auh.mass_kg = {self.cfg.mass_kg}" if self.flood_volume == 0.0 else
                    f"the mass moving with the hull, {self.mass:.1f} kg (auh.mass_kg = {self.cfg.mass_kg} and "
                    f"{self.flood_volume:.4f} m³ of water inside it),")
            raise ValueError(
                f"{what} differs from the displaced mass ρV = "
                f"{self.water.rho_kg_m3 * v:.1f} kg of the '{self.cfg.profile}' hull by {100 * dm:.1f} % "
                f"(allowed 1 %); set auh.mass_kg to it or auh.allow_net_buoyancy: true")
        return v

    @property
    def mass(self) -> float:
        """Mass moving with the hull in kg: the vehicle's and the free-flooding water's."""
        return self.cfg.mass_kg + self.water.rho_kg_m3 * self.flood_volume

    @property
    def bg(self) -> float:
        """Distance (m) from the CB down to the CG of the mass moving with the hull: ``bg_m`` × mass_kg / mass.

        The free-flooding water fills the outer shape about its centre (the CB), so it moves the CG toward the CB
        and leaves the restoring moment ρgV·BG = mass_kg·g·bg_m (when neutrally buoyant) where it was.
        """
        if self.flood_volume == 0.0:
            return self.cfg.bg_m  # (bit for bit: a fit downstream is sensitive to its last digit)
        return self.cfg.bg_m * self.cfg.mass_kg / self.mass

    def meridian(self, n: int | None = None) -> np.ndarray:
        """Meridian points (r, 0, z) of the hull from bottom to top, CB at the origin, shape (n+1, 3).

        Parametrised by an angle θ: r = a |cos θ|^{2/p}, z = c sgn(sin θ) |sin θ|^{2/p}; the ``disc`` profile's
        points are even in arc length (:func:`disc_meridian`).
        """
        n = self.cfg.n_profile if n is None else n
        if self.cfg.profile == "disc":
            rz = disc_meridian(n, self.radius, self.half_height, self.rim_radius)
            return np.stack([rz[:, 0], np.zeros(n + 1), rz[:, 1]], axis=1)
        theta = np.linspace(-0.5 * math.pi, 0.5 * math.pi, n + 1)
        e = 2.0 / self.exponent
        r = self.radius * np.abs(np.cos(theta)) ** e
        z = self.half_height * np.sign(np.sin(theta)) * np.abs(np.sin(theta)) ** e
        r[0] = r[-1] = 0.0
        return np.stack([r, np.zeros_like(r), z], axis=1)

    @cached_property
    def inertia(self) -> np.ndarray:
        """Principal moments (Ixx, Iyy, Izz) about the CG in kg·m², shape (3,).

        Default assumption: a homogeneous solid of the hull shape and mass m (slices of radius r(z):
        dIzz = dm r²/2, dIxx = dm (r²/4 + z²)), taken about its centroid; the ballast that puts the CG
        ``bg_m`` low, and the parallel-axis term m·BG² (0.17 kg·m², 3 % of Ixx), are ignored.
        A homogeneous spheroid gives Ixx = m (a² + c²)/5 ≈ 7.3 kg·m² (NOTES.md). Override with
        ``auh.inertia_kg_m2``.
        """
        if self.cfg.inertia_kg_m2 is not None:
            return np.asarray(self.cfg.inertia_kg_m2, dtype=float)
        return self._homogeneous_inertia(self.mass)

    @cached_property
    def gyration_sq(self) -> np.ndarray:
        """Squared radii of gyration (kxx², kyy², kzz²) of a homogeneous solid of the outer shape, m²."""
        return self._homogeneous_inertia(1.0)

    def _homogeneous_inertia(self, mass: float) -> np.ndarray:
        """(Ixx, Iyy, Izz) of a homogeneous solid of the outer shape and ``mass`` about its centroid, kg·m²."""
        if self.cfg.profile == "disc":
            c, rim = self.half_height, self.rim_radius
            dens = mass / self.outer_volume

            def rd(z: float) -> float:
                return float(disc_radius(z, self.radius, c, rim))

            kw = dict(points=[c - rim], limit=200)
            izz = 2.0 * dens * math.pi * integrate.quad(lambda z: 0.5 * rd(z) ** 4, 0.0, c, **kw)[0]
            ixx = 2.0 * dens * math.pi * integrate.quad(lambda z: 0.25 * rd(z) ** 4 + z * z * rd(z) ** 2, 0.0, c,
                                                        **kw)[0]
            return np.array([ixx, ixx, izz])
        a, c, p = self.radius, self.half_height, self.exponent

        def r(z: float) -> float:
            return a * max(0.0, 1.0 - abs(z / c) ** p) ** (1.0 / p)

        dens = mass / superellipse_volume(a, c, p)
        izz = dens * math.pi * integrate.quad(lambda z: 0.5 * r(z) ** 4, -c, c, limit=200)[0]
        ixx = dens * math.pi * integrate.quad(lambda z: 0.25 * r(z) ** 4 + z * z * r(z) ** 2, -c, c,
                                              limit=200)[0]
        return np.array([ixx, ixx, izz])

    @property
    def mass_matrix(self) -> np.ndarray:
        """6×6 rigid-body mass matrix about the CG (kg, kg·m²)."""
        return np.diag([self.mass, self.mass, self.mass, *self.inertia])

    @property
    def hydrostatic_stiffness(self) -> np.ndarray:
        """6×6 restoring matrix of the fully submerged AUH about its CG.

        Only roll and pitch: the buoyancy ρgV acting BG above the CG gives K44 = K55 = ρ g V BG
        (= m g BG ≈ 44.5 N·m/rad when neutrally buoyant).
        """
        k = self.water.rho_kg_m3 * self.water.g_m_s2 * self.volume * self.bg
        out = np.zeros((6, 6))
        out[3, 3] = out[4, 4] = k
        return out

    def contact(self, pos_s: np.ndarray, ship: Ship) -> tuple[np.ndarray, np.ndarray]:
        """(breaks the surface, overlaps the ship's hull) for the upright AUH at CG positions ``pos_s`` (…, 3) m.

        Boolean arrays of shape …; a NaN position is neither.
        """
        p = np.asarray(pos_s, dtype=float)
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        top = z + self.bg + self.half_height
        bottom = z + self.bg - self.half_height
        surface = top >= 0.0
        hull = (ship.horizontal_distance(x, y) < self.radius) & (bottom < 0.0) & (top > -ship.cfg.draft_m)
        return surface, hull

    def check_position(self, pos_s: np.ndarray | tuple[float, float, float], ship: Ship) -> None:
        """Raise ``ValueError`` if the AUH at CG position ``pos_s`` (m) pierces the surface or the hull."""
        x, y, z = (float(v) for v in pos_s)
        surface, hull = self.contact(np.array([x, y, z]), ship)
        if surface:
            top = z + self.bg + self.half_height
            raise ValueError(f"position z = {z} m puts the AUH's top at {top:.3f} m, above the free surface; "
                             f"allowed z < {-(self.bg + self.half_height):.3f} m")
        if hull:
            raise ValueError(
                f"position ({x}, {y}, {z}) m puts the AUH (radius {self.radius} m) inside the ship's hull "
                f"(|x| ≤ {ship.cfg.length_m / 2} m, |y| ≤ {ship.cfg.beam_m / 2} m, z ≥ {-ship.cfg.draft_m} m); "
                f"allowed: a horizontal clearance ≥ {self.radius} m or z < "
                f"{-ship.cfg.draft_m - self.half_height - self.bg:.3f} m")


@dataclass(frozen=True)
class Ship:
    """The host ship, a box barge floating freely at zero speed (dynamically positioned)."""

    cfg: ShipConfig
    water: WaterConfig

    @property
    def volume(self) -> float:
        """Displaced volume L·B·T in m³."""
        return self.cfg.length_m * self.cfg.beam_m * self.cfg.draft_m

    @property
    def mass(self) -> float:
        """Mass ρ L B T in kg (floating in equilibrium; ≈ 69.7 t for the study's ship)."""
        return self.water.rho_kg_m3 * self.volume

    @property
    def kg(self) -> float:
        """Height of the CG above the keel in m (default: on the waterline)."""
        return self.cfg.draft_m if self.cfg.kg_m is None else self.cfg.kg_m

    @property
    def center_of_mass(self) -> np.ndarray:
        """CG in the ship frame (m); the rotation centre of the ship's DOFs."""
        return np.array([0.0, 0.0, self.kg - self.cfg.draft_m])

    @property
    def mass_matrix(self) -> np.ndarray:
        """6×6 mass matrix about the CG, with radii of gyration from the configuration."""
        m = self.mass
        kxx = self.cfg.roll_gyradius_over_beam * self.cfg.beam_m
        kyy = self.cfg.pitch_gyradius_over_length * self.cfg.length_m
        return np.diag([m, m, m, m * kxx**2, m * kyy**2, m * kyy**2])

    @property
    def metacentric_heights(self) -> tuple[float, float]:
        """Transverse and longitudinal GM of the box in m: KB + BM − KG with BM = I_wp / V."""
        t, b, length = self.cfg.draft_m, self.cfg.beam_m, self.cfg.length_m
        kb = 0.5 * t
        return kb + b * b / (12.0 * t) - self.kg, kb + length * length / (12.0 * t) - self.kg

    @property
    def hydrostatic_stiffness(self) -> np.ndarray:
        """6×6 restoring matrix about the CG: K33 = ρgLB, K44 = ρgV·GM_T, K55 = ρgV·GM_L."""
        rg = self.water.rho_kg_m3 * self.water.g_m_s2
        gmt, gml = self.metacentric_heights
        out = np.zeros((6, 6))
        out[2, 2] = rg * self.cfg.length_m * self.cfg.beam_m
        out[3, 3] = rg * self.volume * gmt
        out[4, 4] = rg * self.volume * gml
        return out

    def horizontal_distance(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Horizontal distance (m) from points (x, y) to the hull's waterplane rectangle (0 inside)."""
        dx = np.maximum(np.abs(np.asarray(x, dtype=float)) - 0.5 * self.cfg.length_m, 0.0)
        dy = np.maximum(np.abs(np.asarray(y, dtype=float)) - 0.5 * self.cfg.beam_m, 0.0)
        return np.hypot(dx, dy)

    def panel_counts(self) -> tuple[int, int, int]:
        """Panels along the length, the beam and the draft for the configured panel size."""
        ps = self.cfg.panel_size_m
        return (max(2, math.ceil(self.cfg.length_m / ps)), max(2, math.ceil(self.cfg.beam_m / ps)),
                max(2, math.ceil(self.cfg.draft_m / ps)))
