"""Hydrodynamic-database configuration: YAML parsed into frozen, validated dataclasses.

Every key that carries a unit says it in its name (``_m``, ``_kg``, ``_deg``, ``_rad_s``, ``_kn``).
Derived quantities (displaced volume, inertia, wavenumbers ...) are computed in :mod:`hydro.bem.bodies`,
never stored here.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np

from hydro import constants as C
from hydro.validation import Range, build, check_range, config, read_mapping

Inertia = Annotated[float, Range(0.0, 1e6, lo_open=True)]
"""A principal moment of inertia, kg·m²."""


@config
class WaterConfig:
    """Water properties."""

    rho_kg_m3: Annotated[float, Range(900.0, 1100.0)] = C.RHO_SEAWATER
    """Density of the water in kg/m³."""
    g_m_s2: Annotated[float, Range(9.7, 9.9)] = C.G
    """Gravitational acceleration in m/s²."""
    depth_m: Annotated[float, Range(0.0, math.inf, lo_open=True)] = math.inf
    """Water depth in m; ``.inf`` for deep water (default)."""

AUH_KEYS_ADDED_LATER = ("rim_radius_m", "free_flooding_volume_m3")
"""AUH keys that hashes leave out while they are unset (files made before them keep their hashes)."""


@config
class AUHConfig:
    """The dish-shaped AUH (reference study, Table 1)."""

    diameter_m: Annotated[float, Range(0.0, 20.0, lo_open=True)] = 1.0
    """Hull diameter in m."""
    height_m: Annotated[float, Range(0.0, 20.0, lo_open=True)] = 0.44
    """Hull height (top to bottom) in m."""
    mass_kg: Annotated[float, Range(0.0, 1000000.0, lo_open=True)] = 122.6
    """Mass in kg."""
    bg_m: float = 0.037
    """Distance from the centre of buoyancy down to the vehicle's centre of gravity in m (the vehicle as weighed:
    the water inside a free-flooding hull moves the CG of the whole toward the CB, :attr:`hydro.bem.bodies.AUH.bg`)."""
    profile: str = "lens"
    """Hull meridian profile: ``lens`` (bi-cone-like, its fullness derived so that the hull is neutrally
    buoyant at ``mass_kg``), ``ellipsoid`` (oblate spheroid; then ``mass_kg`` must equal ρV unless
    ``allow_net_buoyancy``) or ``disc`` (Table 1's outer shape: flat top and bottom, a rim rounded with
    ``rim_radius_m``; a fairing around a pressure hull, the water inside it moving with the vehicle:
    ``free_flooding_volume_m3``)."""
    rim_radius_m: float | None = None
    """Radius of the ``disc`` profile's rounded rim in m (default: half the height, a fully rounded rim)."""
    free_flooding_volume_m3: Annotated[float, Range(0.0, 1e3)] | None = None
    """Water inside the hull's outer shape that moves with it, m³: it adds ρV_f to the mass and inertia, while the
    wave loads act on the outer shape. Default: none for ``lens`` and ``ellipsoid``; for ``disc`` what makes the
    vehicle neutrally buoyant, V_outer − mass_kg/ρ."""
    allow_net_buoyancy: bool = False
    """Accept a hull whose displaced mass ρV differs from ``mass_kg`` by more than 1 %."""
    inertia_kg_m2: tuple[Inertia, Inertia, Inertia] | None = None
    """Principal moments (Ixx, Iyy, Izz) about the CG in kg·m²; default: homogeneous solid of the hull shape."""
    n_profile: Annotated[int, Range(4, 200)] = 10
    """Panels along the meridian (top to bottom) of the axisymmetric mesh."""
    n_theta: Annotated[int, Range(8, 400)] = 20
    """Panels around the axis of the axisymmetric mesh."""

    def __post_init__(self) -> None:
        check_range("auh.bg_m", self.bg_m, 0.0, 0.5 * self.height_m)
        if self.profile not in ("lens", "ellipsoid", "disc"):
            raise ValueError(f"auh.profile = {self.profile!r}; allowed values are 'lens', 'ellipsoid', 'disc'")
        if self.rim_radius_m is not None:
            if self.profile != "disc":
                raise ValueError(f"auh.rim_radius_m = {self.rim_radius_m} is for profile 'disc', not {self.profile!r}")
            object.__setattr__(self, "rim_radius_m", float(check_range(
                "auh.rim_radius_m", self.rim_radius_m, 0.0, min(0.5 * self.height_m, 0.5 * self.diameter_m),
                lo_open=True)))


@config
class ShipConfig:
    """The host ship: a box barge (reference study: L = 20 m, B = 4 m, T = 0.85 m), CG on the waterline."""

    length_m: Annotated[float, Range(1.0, 400.0)] = 20.0
    """Waterline length in m."""
    beam_m: Annotated[float, Range(0.5, 80.0)] = 4.0
    """Beam in m."""
    draft_m: Annotated[float, Range(0.05, 30.0)] = 0.85
    """Draft in m."""
    kg_m: float | None = None
    """Height of the CG above the keel in m; default: on the waterline (= draft), the study's frame origin."""
    panel_size_m: Annotated[float, Range(0.05, 10.0)] = 0.5
    """Target hull panel size in m."""
    lid_panel_size_m: Annotated[float, Range(0.05, 20.0)] = 1.0
    """Target panel size of the interior lid (removes irregular frequencies) in m."""
    roll_gyradius_over_beam: Annotated[float, Range(0.05, 1.0)] = 0.35
    """Roll radius of gyration as a fraction of the beam (a common value for barges)."""
    pitch_gyradius_over_length: Annotated[float, Range(0.05, 1.0)] = 0.25
    """Pitch and yaw radius of gyration as a fraction of the length."""
    roll_damping_ratio: Annotated[float, Range(0.0, 1.0)] = 0.05
    """Viscous roll damping of the ship as a fraction of critical (bilge keels, eddies)."""
    pitch_damping_ratio: Annotated[float, Range(0.0, 1.0)] = 0.05
    """Viscous pitch damping of the ship as a fraction of critical."""

    def __post_init__(self) -> None:
        if self.kg_m is not None:
            check_range("ship.kg_m", self.kg_m, 0.0, 4.0 * self.draft_m)


@config
class FrequencyConfig:
    """Wave frequencies, evenly spaced."""

    min_rad_s: Annotated[float, Range(0.0, 20.0, lo_open=True)] = 0.2
    """Lowest angular frequency in rad/s."""
    max_rad_s: float = 3.5
    """Highest angular frequency in rad/s."""
    count: Annotated[int, Range(2, 1000)] = 34
    """Number of frequencies."""

    def __post_init__(self) -> None:
        check_range("frequencies.max_rad_s", self.max_rad_s, self.min_rad_s, 20.0, lo_open=True)

    @property
    def omegas(self) -> np.ndarray:
        """Angular frequencies in rad/s, shape (count,)."""
        return np.linspace(self.min_rad_s, self.max_rad_s, int(self.count))


@config
class NearGridConfig:
    """Multibody (AUH + ship) positions in the ship frame; y ≤ 0 side, mirrored to y > 0 by symmetry."""

    x_m: tuple[float, ...] = (-16.0, -13.0, -11.5, -10.0, -8.0, -6.0, -4.0, -2.0, 0.0, 2.0, 3.0, 5.0, 7.0, 8.5,
                              10.0, 11.5, 13.0, 16.0)
    """Longitudinal positions in m (ascending)."""
    y_m: tuple[float, ...] = (-8.0, -5.0, -3.5, -3.25, -3.0, -2.7, -2.4, -2.1, -1.8, -1.5, -1.2, 0.0)
    """Transverse positions in m (ascending, all ≤ 0; the side y > 0 follows by mirror symmetry)."""
    z_m: tuple[float, ...] = (-2.0,)
    """Depths of the AUH's CG in m (z up, so negative; ascending)."""
    frequency_stride: Annotated[int, Range(1, 20)] = 2
    """The multibody is solved at every ``frequency_stride``-th frequency of the database (and its last): what it
    adds to the small-body model on the fine flow grid is smooth in ω (its ω-interpolation errs by 0.7 % of the
    ship's part of the load at the 95th percentile, against 22 % for the ship's part itself), and the multibody
    pieces are nine in ten of a build's time."""
    low_stride: Annotated[int, Range(0, 20)] = 4
    """Stride below ``low_below_rad_s`` (0: ``frequency_stride`` throughout). In long waves the ship's part of the
    AUH's load is small and changes slowly with ω, so the multibody can be solved more sparsely there."""
    low_below_rad_s: Annotated[float, Range(0.0, 20.0)] = 1.6
    """Frequency (rad/s) below which ``low_stride`` applies."""

    def __post_init__(self) -> None:
        for name in ("x_m", "y_m", "z_m"):
            vals = tuple(float(v) for v in getattr(self, name))
            object.__setattr__(self, name, vals)
            if len(vals) < 1 or any(b <= a for a, b in zip(vals, vals[1:], strict=False)):
                raise ValueError(f"near_grid.{name} must be strictly ascending and non-empty, got {vals}")
        if max(self.y_m) > 0.0:
            raise ValueError(f"near_grid.y_m must be ≤ 0 (the y > 0 side is mirrored), got max {max(self.y_m)}")
        if max(self.z_m) >= 0.0:
            raise ValueError(f"near_grid.z_m must be < 0 (below the free surface), got max {max(self.z_m)}")


@config
class FarGridConfig:
    """Field points where the ship's scattered and radiated waves are evaluated (ship alone)."""

    half_width_m: Annotated[float, Range(5.0, 500.0)] = 50.0
    """The grid covers x, y in [-half_width_m, half_width_m] m around the ship's CG."""
    spacing_m: float = 1.25
    """Grid spacing in m (a quarter wave at 3.5 rad/s: at 2.5 m the bicubic erred by up to 20 % of the excitation
    where the ship's waves cancel the incident one, at 1.25 m by 0.5 %)."""
    z_m: Annotated[float, Range(-1000.0, 0.0, hi_open=True)] = -2.0
    """Depth of the field points in m (the propagating field is carried to other depths by e^{kz})."""

    def __post_init__(self) -> None:
        check_range("far_grid.spacing_m", self.spacing_m, 0.1, self.half_width_m)

    @property
    def axis_m(self) -> np.ndarray:
        """Grid coordinates along x and along y in m (symmetric about 0)."""
        n = int(round(self.half_width_m / self.spacing_m))
        return np.arange(-n, n + 1) * self.spacing_m


@config
class BlendConfig:
    """Hand-over from the multibody (near) model to the far-field model, by horizontal distance to the hull."""

    inner_m: Annotated[float, Range(0.0, 100.0)] = 3.0
    """Up to this distance from the hull only the multibody model is used (m)."""
    outer_m: float = 6.0
    """From this distance on only the far-field model is used (m)."""

    def __post_init__(self) -> None:
        check_range("blend.outer_m", self.outer_m, self.inner_m, 200.0, lo_open=True)


@config
class AloneMeshConfig:
    """Mesh of the AUH-alone solves (axisymmetric, so a fine one is cheap).

    The AUH's own coefficients come from these; the multibody solves, on the coarser ``auh`` mesh, give
    only the ship's increment to them (multibody minus AUH alone on the same mesh).
    """

    n_profile: Annotated[int, Range(4, 400)] = 32
    """Panels along the meridian."""
    n_theta: Annotated[int, Range(8, 800)] = 32
    """Panels around the axis."""


@config
class DriftConfig:
    """Control surface on which the mean (drift) loads are integrated (:mod:`hydro.bem.drift`).

    A spheroid about the AUH's centre of buoyancy, in the water all round: the mean momentum flux through it
    is the mean load on the AUH whatever its shape, so it is kept clear of the knife-edge rim, where the body
    velocity is singular. Near the surface its half-height shrinks to keep ``clearance_m`` below z = 0.
    """

    radius_m: Annotated[float, Range(0.0, 20.0, lo_open=True)] = 0.75
    """Horizontal semi-axis in m (the AUH's radius is 0.5 m)."""
    half_height_m: Annotated[float, Range(0.0, 20.0, lo_open=True)] = 0.5
    """Vertical semi-axis in m (largest; see above)."""
    n_polar: Annotated[int, Range(4, 200)] = 12
    """Gauss–Legendre points from pole to pole (12 × 24 agree with 24 × 48 within 0.1 % of the largest load)."""
    n_azimuth: Annotated[int, Range(8, 400)] = 24
    """Equally spaced azimuths (the AUH-alone form for two wave directions is tabulated every 2π/n_azimuth)."""
    clearance_m: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 0.05
    """Least distance in m between the surface and the AUH, the free surface, the hull or the sea floor."""


@config
class HydroConfig:
    """Everything that determines the hydrodynamic database."""

    name: str = "default"
    water: WaterConfig = field(default_factory=WaterConfig)
    auh: AUHConfig = field(default_factory=AUHConfig)
    ship: ShipConfig = field(default_factory=ShipConfig)
    frequencies: FrequencyConfig = field(default_factory=FrequencyConfig)
    headings_deg: tuple[Annotated[float, Range(0.0, 180.0)], ...] = (0.0, 45.0, 90.0, 135.0, 180.0)
    """Wave headings in degrees (direction the waves travel toward, from the ship's x axis toward y);
    their mirror images (−β) are solved too, so the database holds both."""
    near_grid: NearGridConfig = field(default_factory=NearGridConfig)
    near_flow_spacing_m: Annotated[float, Range(0.05, 5.0)] = 0.5
    """Spacing in m of the fine grid of field points over the multibody grid's area (y ≤ 0, its depths) where the
    ship's scattered and radiated flow is tabulated: near the hull the flow (the bilge's above all) changes faster
    than the multibody grid samples it, so the ship's part of the AUH's load is carried by the small-body model on
    this flow, and the multibody grid only corrects it (:mod:`hydro.bem.database`)."""
    far_grid: FarGridConfig = field(default_factory=FarGridConfig)
    alone_mesh: AloneMeshConfig = field(default_factory=AloneMeshConfig)
    blend: BlendConfig = field(default_factory=BlendConfig)
    alone_z_m: tuple[float, ...] = (-12.0, -8.0, -5.0, -3.0, -2.0, -1.5, -1.0, -0.6)
    """Depths in m at which the AUH alone is solved (ascending, < -height/2)."""
    alone_high_frequencies: FrequencyConfig = field(default_factory=lambda: FrequencyConfig(3.75, 12.0, 34))
    """Frequencies above ``frequencies`` at which the AUH alone is solved too (its radiation to beyond the damping
    peak, for the radiation-memory fit); its infinite-frequency added mass A∞ is solved besides."""
    drift: DriftConfig = field(default_factory=DriftConfig)
    inflow_speeds_kn: tuple[Annotated[float, Range(0.0, 10.0)], ...] = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
    """Inflow (current) speeds in kn of extra multibody solves (the study's Fig. 7): both bodies advance at
    this speed along +x through the water, i.e. a current toward −x (Capytaine's forward-speed,
    encounter-frequency approximation, which holds for every body of the multibody alike)."""
    inflow_positions_m: tuple[tuple[float, float, float], ...] = ((3.0, -2.4, -2.0),)
    """AUH CG positions (ship frame, m) of the inflow solves."""
    inflow_headings_deg: tuple[Annotated[float, Range(-360.0, 360.0)], ...] = (0.0,)
    """Wave headings (deg) of the inflow solves."""
    inflow_frequencies: FrequencyConfig = field(default_factory=lambda: FrequencyConfig(0.3, 3.3, 11))
    """Wave frequencies of the inflow solves (forward-speed solves cost ≈ 30× a zero-speed one)."""

    def __post_init__(self) -> None:
        hd = tuple(float(h) for h in self.headings_deg)
        object.__setattr__(self, "headings_deg", hd)
        if len(hd) < 1:
            raise ValueError("headings_deg must list at least one heading")
        az = tuple(float(z) for z in self.alone_z_m)
        object.__setattr__(self, "alone_z_m", az)
        if any(b <= a for a, b in zip(az, az[1:], strict=False)) or not az:
            raise ValueError(f"alone_z_m must be strictly ascending and non-empty, got {az}")
        z_top = -(0.5 * self.auh.height_m + self.auh.bg_m)  # hull top at z_cg + bg + height/2
        if max(az) >= z_top:
            raise ValueError(f"alone_z_m: max {max(az)} m leaves the AUH above the free surface; "
                             f"allowed < {z_top:.3f} m")
        if max(self.near_grid.z_m) >= -self.ship.draft_m:
            raise ValueError(f"near_grid.z_m: max {max(self.near_grid.z_m)} m; the ship's flow tabulated at these "
                             f"depths would cross the hull: allowed < {-self.ship.draft_m} m (below the keel)")
        if self.far_grid.z_m > -self.ship.draft_m:
            raise ValueError(f"far_grid.z_m = {self.far_grid.z_m} m would put field points inside the hull; "
                             f"allowed < {-self.ship.draft_m} m (below the keel)")
        ratio = self.far_grid.half_width_m / self.far_grid.spacing_m
        if abs(ratio - round(ratio)) > 1e-9:
            raise ValueError(f"far_grid.half_width_m = {self.far_grid.half_width_m:g} must be a multiple of "
                             f"far_grid.spacing_m = {self.far_grid.spacing_m:g}")
        if self.alone_high_frequencies.min_rad_s <= self.frequencies.max_rad_s:
            raise ValueError(f"alone_high_frequencies.min_rad_s = {self.alone_high_frequencies.min_rad_s:g} rad/s "
                             f"must lie above frequencies.max_rad_s = {self.frequencies.max_rad_s:g} rad/s")
        sp = tuple(float(s) for s in self.inflow_speeds_kn)
        object.__setattr__(self, "inflow_speeds_kn", sp)
        pos = tuple(tuple(float(v) for v in p) for p in self.inflow_positions_m)
        if any(len(p) != 3 for p in pos) or (sp and not pos):
            raise ValueError(f"inflow_positions_m must be a non-empty list of [x, y, z] in m, got {pos}")
        object.__setattr__(self, "inflow_positions_m", pos)
        ih = tuple(float(h) for h in self.inflow_headings_deg)
        object.__setattr__(self, "inflow_headings_deg", ih)

    @property
    def all_headings_rad(self) -> np.ndarray:
        """Configured headings and their mirror images, in rad in [0, 2π), sorted, unique."""
        hd = np.radians(np.asarray(self.headings_deg))
        allh = np.mod(np.concatenate([hd, -hd]), 2 * np.pi)
        return np.unique(np.round(allh, 12))

    @property
    def near_flow_axes(self) -> tuple[list[float], list[float]]:
        """The fine flow grid's x and y (≤ 0) axes in m: the multibody grid's area, ``near_flow_spacing_m`` apart."""
        h = self.near_flow_spacing_m
        ng = self.near_grid
        nx0, nx1 = math.floor(min(ng.x_m) / h + 1e-9), math.ceil(max(ng.x_m) / h - 1e-9)
        ny0 = math.floor(min(ng.y_m) / h + 1e-9)
        return [float(i * h) for i in range(nx0, nx1 + 1)], [float(j * h) for j in range(ny0, 1)]

    @property
    def near_frequency_indices(self) -> list[int]:
        """Indices into ``frequencies.omegas`` at which the multibody is solved.

        Every ``low_stride``-th from the first below ``low_below_rad_s``, then every ``frequency_stride``-th from
        the first frequency at or above it, and the last.
        """
        ng, n = self.near_grid, self.frequencies.count
        if ng.low_stride == 0:
            return sorted(set(range(0, n, ng.frequency_stride)) | {n - 1})
        first_high = int(np.searchsorted(self.frequencies.omegas, ng.low_below_rad_s - 1e-9))
        return sorted(set(range(0, first_high, ng.low_stride)) | set(range(first_high, n, ng.frequency_stride))
                      | {n - 1})

    @property
    def alone_omegas(self) -> np.ndarray:
        """Frequencies of the AUH-alone solves in rad/s: the database's band, then the high band above it."""
        return np.concatenate([self.frequencies.omegas, self.alone_high_frequencies.omegas])

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (lists, floats) used for hashing and provenance."""
        d = asdict(self)
        for key in AUH_KEYS_ADDED_LATER:  # unset, they leave the hash of every earlier database as it was
            if d["auh"].get(key) is None:
                d["auh"].pop(key, None)

        def clean(o: Any) -> Any:
            if isinstance(o, dict):
                return {k: clean(v) for k, v in o.items()}
            if isinstance(o, list | tuple):
                return [clean(v) for v in o]
            if isinstance(o, float) and math.isinf(o):
                return "inf"
            return o

        return clean(d)

    def sha256(self) -> str:
        """Hash of the canonical JSON form of the configuration (after defaults are filled in)."""
        return config_sha256(self.to_dict())

    @staticmethod
    def from_dict(data: dict[str, Any]) -> HydroConfig:
        """Build and validate a configuration from plain data (as read from YAML, or its provenance's "inf")."""
        return build(HydroConfig, data, "hydro config")


def config_sha256(data: dict[str, Any]) -> str:
    """Hash of a configuration's plain-data form (:meth:`HydroConfig.to_dict`) as its canonical JSON.

    A database stores this form and its hash; its reader hashes the stored form itself, so that a database built
    by an earlier version, which kept a YAML integer such as ``depth_m: 30`` as an integer where the configuration
    now holds 30.0, still reads (and is compared with an expected configuration by value).
    """
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def load_hydro_config(path: str | Path) -> HydroConfig:
    """Read a hydro YAML file into a validated :class:`HydroConfig`."""
    return HydroConfig.from_dict(read_mapping(path, "hydro config"))
