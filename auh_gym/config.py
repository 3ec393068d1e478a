"""Environment configuration: frozen, validated dataclasses read from ``configs/env/*.yaml``.

Units are in the key names (``_m``, ``_s``, ``_deg``, ``_m_s``); ranges are ``[low, high]`` pairs drawn
uniformly at every reset (equal ends fix the value). Sensor noise comes from named presets
(``configs/env/sensors.yaml``) that a config names and may override field by field.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import field
from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import StrictBool

from hydro.sim.config import Timing
from hydro.validation import Ends, Range, Span, build, check_range, config, deep_merge, read_mapping

ROOT = Path(__file__).resolve().parents[1]
"""The project root (configs and the shipped database are found relative to it)."""
CONFIG_DIR = ROOT / "configs" / "env"


def resolve(path: str | Path) -> Path:
    """A path as given if it exists, else relative to the project root."""
    p = Path(path)
    return p if p.is_absolute() or p.exists() else ROOT / p


@config
class AreaConfig:
    """The operating area (ship frame, m): leaving it ends the episode; the coefficient table spans it."""

    x_m: Annotated[Span, Ends(-1e3, 1e3)] = (-22.5, 27.5)
    y_m: Annotated[Span, Ends(-1e3, 1e3)] = (-30.0, 0.0)
    z_m: Annotated[Span, Ends(-1e3, 1e3)] = (-6.0, 0.0)
    """Bounds of the CG, m (z up; 0: up to the surface, where breaching ends the episode first)."""
    z_nodes_m: tuple[float, ...] = (-6.0, -4.0, -3.0, -2.5, -2.0, -1.5, -1.0, -0.6)
    """Depth layers of the coefficient table, m (horizontally the database's own grid is used); above the top
    layer its coefficients are held (the wave's depth decay still follows the depth)."""

    def __post_init__(self) -> None:
        z = tuple(float(v) for v in self.z_nodes_m)
        if any(b <= a for a, b in zip(z, z[1:], strict=False)) or z[0] > self.z_m[0] or z[-1] > self.z_m[1]:
            raise ValueError(f"area.z_nodes_m = {list(z)} must ascend, start at or below area.z_m[0] and stay "
                             f"within area.z_m = {list(self.z_m)}")
        object.__setattr__(self, "z_nodes_m", z)


@config
class StartConfig:
    """Where an episode starts: a horizontal range and bearing from the station, a depth and a yaw."""

    range_m: Annotated[Span, Ends(0.0, 500.0)] = (12.0, 22.0)
    """Horizontal distance from the station, m."""
    bearing_deg: Annotated[Span, Ends(-360.0, 720.0)] = (210.0, 330.0)
    """Direction from the station, deg, from the ship's x axis toward y (270: straight out to port, −y)."""
    z_m: Annotated[Span, Ends(-100.0, 0.0)] = (-4.0, -1.5)
    yaw_deg: Annotated[Span, Ends(-360.0, 360.0)] = (-180.0, 180.0)
    speed_m_s: Annotated[Span, Ends(0.0, 3.0)] = (0.0, 0.0)
    """Initial speed through the water in a random horizontal direction, m/s."""


HS_ENVELOPE_M = (0.0, 5.0)
"""Significant wave heights an environment takes (its configured range and any scenario's), m."""
TP_ENVELOPE_S = (1.0, 25.0)
"""Peak periods an environment takes, s."""


@config
class SeaConfig:
    """The seeded sea of each episode: one long-crested P–M or JONSWAP sea from a list of headings."""

    spectrum: str = "pm"
    """``pm`` (Pierson–Moskowitz) or ``jonswap`` (γ = 3.3)."""
    hs_m: Annotated[Span, Ends(*HS_ENVELOPE_M)] = (0.25, 1.0)
    tp_s: Annotated[Span, Ends(*TP_ENVELOPE_S)] = (4.0, 8.0)
    headings_deg: tuple[float, ...] = (0.0, 45.0, 90.0, 135.0, 180.0, 270.0)
    """Directions the waves travel toward, deg, ship frame (database headings); one is drawn per episode."""
    n_components: Annotated[int, Range(1, 400)] = 24
    """Wave components per heading (fixed jittered frequencies; each episode draws amplitudes and phases)."""
    omega_min_rad_s: Annotated[float, Range(0.01, 10.0)] = 0.4
    omega_max_rad_s: float = 3.4
    component_seed: int = 0
    """Seed of the fixed frequency jitter (part of the environment's definition, not of an episode)."""

    def __post_init__(self) -> None:
        if self.spectrum not in ("pm", "jonswap"):
            raise ValueError(f"sea.spectrum = {self.spectrum!r}; allowed: 'pm', 'jonswap'")
        heads = tuple(float(h) for h in self.headings_deg)
        if not heads:
            raise ValueError("sea.headings_deg must name at least one heading")
        object.__setattr__(self, "headings_deg", heads)
        check_range("sea.omega_max_rad_s", self.omega_max_rad_s, self.omega_min_rad_s, 10.0, lo_open=True)

    @property
    def calm(self) -> bool:
        """No waves in any episode."""
        return self.hs_m[1] == 0.0


@config
class CurrentRange:
    """The current of each episode (uniform, horizontal)."""

    speed_m_s: Annotated[Span, Ends(0.0, 3.0)] = (0.0, 0.1)
    direction_deg: Annotated[Span, Ends(-360.0, 720.0)] = (0.0, 360.0)
    """Direction the current flows toward, deg, from the ship's x axis toward y."""


@config
class ModelRandomisation:
    """Relative spread (± fraction, uniform) of the vehicle's parameters per episode."""

    mass_rel: Annotated[float, Range(0.0, 0.05)] = 0.002
    """Mass (weight and translational inertia; the displaced volume stays): ±0.2 % = ±2.4 N, which the
    buoyancy engines (±10 N) can trim."""
    inertia_rel: Annotated[float, Range(0.0, 0.5)] = 0.1
    """Roll, pitch and yaw moments of inertia."""
    damping_rel: Annotated[float, Range(0.0, 0.9)] = 0.2
    """Quadratic drag and linear damping (roll and pitch's ratio of critical too, unless ``calibrated_damping``)."""
    calibrated_damping: StrictBool = True
    """Draw the roll and pitch damping ratio within the simulation config's calibrated 95 % interval
    (``damping.roll_pitch_damping_ratio_interval``, which ``auh calibrate`` writes): triangular, from the interval's
    low end through the config's ratio to its high end. Without an interval in the config, or false: the ratio is
    scaled by ``damping_rel`` with the rest."""


@config
class UsblConfig:
    """Ship-mounted USBL transceiver: fixes of the AUH's position in the ship frame."""

    period_s: Annotated[float, Range(0.1, 60.0)] = 1.0
    """Interval between interrogations."""
    sound_speed_m_s: Annotated[float, Range(1000.0, 2000.0)] = 1500.0
    processing_latency_s: Annotated[float, Range(0.0, 10.0)] = 0.1
    """Added to the acoustic travel time range / sound speed: the fix arrives this much later."""
    range_sigma_m: Annotated[float, Range(0.0, 100.0)] = 0.02
    range_sigma_rel: Annotated[float, Range(0.0, 100.0)] = 0.003
    """Slant-range noise: σ = range_sigma_m + range_sigma_rel · range."""
    bearing_sigma_deg: Annotated[float, Range(0.0, 100.0)] = 0.3
    """Noise of each of the two direction angles (azimuth, elevation)."""
    dropout_prob: Annotated[float, Range(0.0, 1.0)] = 0.05
    dropout_prob_per_m: Annotated[float, Range(0.0, 1.0)] = 0.002
    """A ping is lost with probability dropout_prob + dropout_prob_per_m · range (capped at 1)."""
    attitude_sigma_deg: Annotated[float, Range(0.0, 100.0)] = 0.1
    """Error of the ship's attitude sensor, per axis, turning the fix about the transceiver."""
    motion_compensation: Annotated[float, Range(0.0, 1.0)] = 0.9
    """Fraction of the ship's own roll, pitch and yaw motion the fix is corrected for (1: perfect)."""
    transceiver_m: tuple[float, float, float] = (3.0, -2.0, -0.85)
    """Transceiver position, ship frame (default: on the keel line below the station)."""


@config
class ScalarSensor:
    """A sampled, noisy sensor (depth, compass)."""

    period_s: Annotated[float, Range(0.01, 60.0)] = 0.1
    sigma: Annotated[float, Range(0.0, 100.0)] = 0.01
    """Noise standard deviation in the sensor's unit (depth: m; compass: deg)."""


@config
class DvlConfig:
    """Doppler velocity log: the body-frame velocity relative to what its beams lock on (its mode, per sample).

    Bottom track (over ground) within ``bottom_range_m`` of the seabed; else hull track (relative to the ship's
    hull above) where an upward-looking head sees the hull; else water track (relative to the water layer
    ``water_layer_m`` below, its current and wave orbital velocity included).
    """

    period_s: Annotated[float, Range(0.01, 60.0)] = 0.2
    sigma_m_s: Annotated[float, Range(0.0, 10.0)] = 0.005
    sigma_rel: Annotated[float, Range(0.0, 1.0)] = 0.01
    """Noise: σ = sigma_m_s + sigma_rel · speed."""
    dropout_prob: Annotated[float, Range(0.0, 1.0)] = 0.01
    """A lost sample keeps the last one."""
    bottom_range_m: Annotated[float, Range(0.0, 1000.0)] = 75.0
    """Altitude above the seabed within which it bottom-tracks (deep water: never)."""
    water_layer_m: Annotated[float, Range(0.1, 100.0)] = 3.0
    """Water track: distance below the CG of the water layer it measures against."""
    hull_track: StrictBool = True
    """An upward-looking head: hull track where the ship's keel is within ``hull_range_m`` above and its beams
    (``beam_angle_deg`` from the vertical) reach the hull's footprint."""
    hull_range_m: Annotated[float, Range(0.0, 100.0)] = 20.0
    beam_angle_deg: Annotated[float, Range(0.0, 60.0)] = 30.0


@config
class ShipMruConfig:
    """The ship's motion-reference unit, sent to the vehicle: roll, pitch, rates and the station point's motion.

    Two links: acoustic (the USBL transceiver's modem, everywhere, slow and late: range / sound speed +
    ``acoustic_latency_s``) and optical (a modem at the station, within ``optical_range_m`` of it, fast). The
    vehicle holds the newest sample it has received; ``enabled: false`` switches the sensor off (its block reads
    0 and its age the bound).
    """

    enabled: StrictBool = True
    acoustic_period_s: Annotated[float, Range(0.1, 60.0)] = 3.0
    acoustic_latency_s: Annotated[float, Range(0.0, 10.0)] = 0.3
    """Processing latency, added to the acoustic travel time from the USBL transceiver."""
    acoustic_dropout_prob: Annotated[float, Range(0.0, 1.0)] = 0.1
    optical_range_m: Annotated[float, Range(0.0, 100.0)] = 5.0
    """The optical link works within this distance of the station point."""
    optical_period_s: Annotated[float, Range(0.01, 60.0)] = 0.1
    optical_latency_s: Annotated[float, Range(0.0, 10.0)] = 0.02
    optical_dropout_prob: Annotated[float, Range(0.0, 1.0)] = 0.02
    attitude_sigma_deg: Annotated[float, Range(0.0, 100.0)] = 0.05
    rate_sigma_deg_s: Annotated[float, Range(0.0, 100.0)] = 0.1
    heave_sigma_m: Annotated[float, Range(0.0, 10.0)] = 0.02
    """Noise of the station point's heave."""
    velocity_sigma_m_s: Annotated[float, Range(0.0, 10.0)] = 0.01
    acceleration_sigma_m_s2: Annotated[float, Range(0.0, 10.0)] = 0.02
    """Noise of the station point's velocity and acceleration, per axis."""


@config
class ImuConfig:
    """Attitude and rate sensor (the flume's WT901BLE: 0.05° stability at 10 Hz)."""

    period_s: Annotated[float, Range(0.01, 60.0)] = 0.1
    attitude_sigma_deg: float = 0.05
    rate_sigma_deg_s: float = 0.1


@config
class SensorConfig:
    """All the vehicle's sensors; ``quality`` scales every noise per episode (uniform in the range)."""

    usbl: UsblConfig = field(default_factory=UsblConfig)
    depth: ScalarSensor = field(default_factory=lambda: ScalarSensor(0.1, 0.01))
    compass: ScalarSensor = field(default_factory=lambda: ScalarSensor(0.1, 0.5))
    dvl: DvlConfig = field(default_factory=DvlConfig)
    imu: ImuConfig = field(default_factory=ImuConfig)
    ship_mru: ShipMruConfig = field(default_factory=ShipMruConfig)
    quality: Annotated[Span, Ends(0.0, 10.0)] = (1.0, 1.0)
    """Noise multiplier drawn per episode (0: noise-free; dropouts and latency stay)."""


@config
class RewardConfig:
    """Weights of the named reward terms (the one place they are set) and their shaping constants."""

    progress: float = 1.0
    """Per metre of distance to the station gained this step."""
    distance: float = 0.01
    """Per metre of distance to the station, every step."""
    station_motion: float = 0.5
    """Per m/s of velocity relative to the (moving) station plus per rad/s of angular rate relative to the ship's,
    when within ``motion_radius_m`` of it."""
    energy: float = 0.01
    """Per unit of Σ (thrust / max thrust)² over the thrusters."""
    safety: float = 1.0
    """Per unit of intrusion into the safety margins from the hull and the surface (0 … 1 each)."""
    success: float = 100.0
    """Once, when the hold succeeds."""
    failure: float = 100.0
    """Once, subtracted on collision, breaching, leaving the area or a non-finite state."""
    motion_radius_m: float = 2.0
    safety_margin_m: float = 0.5
    rate_weight_s: float = 1.0
    """Angular rate (rad/s) to velocity (m/s) exchange in the motion term, m."""


@config
class SuccessConfig:
    """Holding the station: within the tolerances for ``hold_s`` without a break."""

    position_tol_m: float = 0.5
    speed_tol_m_s: float = 0.25
    """Velocity relative to the (moving) station point."""
    rate_tol_deg_s: float = 5.0
    """Angular rate relative to the ship's, |ω − ω_ship|."""
    hold_s: float = 10.0
    terminate: bool = True
    """End the episode at success (``False``: keep holding until the time limit)."""


@config
class EnvConfig(Timing):
    """Everything an environment is made of.

    Its time steps, ``sim_dt_s``, ``ctrl_dt_s`` (one env step) and ``wave_ramp_s``, are
    :class:`hydro.sim.config.Timing`'s, and override the simulation config's.
    """

    sim_config: str = "configs/sim/default.yaml"
    """The vehicle's simulation config (database, damping, actuators); this config's time steps override its."""
    time_limit_s: float = 300.0
    station_m: tuple[float, float, float] = (3.0, -2.4, -2.0)
    """The recovery station, ship frame (it moves with the ship's motion)."""
    action_mode: str = "wrench"
    """``wrench``: 7 actions (X, Y, Z forces, K, M, N moments, buoyancy rate) allocated to the thrusters;
    ``thrusters``: 9 actions (4 thrusts, 4 vectoring angles, buoyancy rate)."""
    privileged: bool = False
    """Append the true state to the observation (research only; off by default)."""
    area: AreaConfig = field(default_factory=AreaConfig)
    start: StartConfig = field(default_factory=StartConfig)
    sea: SeaConfig = field(default_factory=SeaConfig)
    current: CurrentRange = field(default_factory=CurrentRange)
    model: ModelRandomisation = field(default_factory=ModelRandomisation)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    success: SuccessConfig = field(default_factory=SuccessConfig)

    def __post_init__(self) -> None:
        super().__post_init__()
        check_range("time_limit_s", self.time_limit_s, self.ctrl_dt_s, 1e6)
        if self.action_mode not in ("wrench", "thrusters"):
            raise ValueError(f"action_mode = {self.action_mode!r}; allowed: 'wrench', 'thrusters'")
        st = tuple(float(v) for v in self.station_m)
        if len(st) != 3:
            raise ValueError(f"station_m must be three numbers (x, y, z in m), got {self.station_m!r}")
        object.__setattr__(self, "station_m", st)
        a = self.area
        for i, name in enumerate("xyz"):
            lo, hi = (a.x_m, a.y_m, a.z_m)[i]
            if not lo < st[i] < hi:
                raise ValueError(f"station_m[{i}] = {st[i]} m lies outside area.{name}_m = [{lo}, {hi}]")
        # every start the ranges allow must lie inside the area (sampled on the sector's corners and edges)
        s = self.start
        for r in s.range_m:
            for k in range(9):
                b = math.radians(s.bearing_deg[0] + (s.bearing_deg[1] - s.bearing_deg[0]) * k / 8)
                x, y = st[0] + r * math.cos(b), st[1] + r * math.sin(b)
                if not (a.x_m[0] < x < a.x_m[1] and a.y_m[0] < y < a.y_m[1]):
                    raise ValueError(f"start.range_m {list(s.range_m)} and bearing_deg {list(s.bearing_deg)} reach "
                                     f"({x:.1f}, {y:.1f}) m, outside the area x {list(a.x_m)}, y {list(a.y_m)}")
        if not (a.z_m[0] < s.z_m[0] and s.z_m[1] < a.z_m[1]):
            raise ValueError(f"start.z_m {list(s.z_m)} must lie inside area.z_m {list(a.z_m)}")

    @property
    def max_steps(self) -> int:
        """Control steps before truncation."""
        return int(round(self.time_limit_s / self.ctrl_dt_s))


def sensor_presets() -> dict[str, dict[str, Any]]:
    """The named sensor presets of ``configs/env/sensors.yaml``."""
    data = yaml.safe_load((CONFIG_DIR / "sensors.yaml").read_text())
    return dict(data["presets"])


def _sensor_data(data: Any) -> dict[str, Any]:
    """``sensors: <preset>`` or ``{preset: <name>, <overrides>...}``, as the preset's data with the overrides."""
    if isinstance(data, str):
        data = {"preset": data}
    if not isinstance(data, Mapping):
        raise ValueError(f"sensors must be a preset name or a mapping, got {data!r}")
    data = dict(data)
    presets = sensor_presets()
    name = data.pop("preset", "typical")
    if name not in presets:
        raise ValueError(f"sensors.preset = {name!r}; allowed: {sorted(presets)}")
    return deep_merge(presets[name], data)


def env_config_from_dict(data: Mapping[str, Any], where: str = "env config") -> EnvConfig:
    """An :class:`EnvConfig` from a (YAML-shaped) mapping; unknown keys raise ``ValueError``."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{where} must be a mapping, got {data!r}")
    data = dict(data)
    base = data.pop("base", None)
    if base is not None:
        data = deep_merge(_read(resolve(base)), data)
        data.pop("base", None)
    data["sensors"] = _sensor_data(data.get("sensors", "typical"))
    return build(EnvConfig, data, where)


def _read(path: Path) -> dict[str, Any]:
    data = read_mapping(path, "environment config")
    if "base" in data:
        base = data.pop("base")
        data = deep_merge(_read(resolve(base)), data)
    return data


def load_env_config(path: str | Path, overrides: Mapping[str, Any] | None = None) -> EnvConfig:
    """Read an environment YAML (which may name a ``base`` file it extends), then apply ``overrides``."""
    data = _read(resolve(path))
    if overrides:
        data = deep_merge(data, overrides)
    return env_config_from_dict(data, str(path))
