"""Time-domain simulation configuration (``configs/sim/*.yaml``): frozen, validated dataclasses.

What the hydrodynamic database cannot hold: viscous damping, the current, the actuators and the time
steps. ``auh simulate`` and ``auh hydro rao --config`` read the same file, so the frequency-domain RAO and
the time-domain model use the same damping and mass properties. Units are in the key names.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import field
from pathlib import Path
from typing import Annotated, Any

import numpy as np

from hydro.validation import Range, build, check_range, config, read_mapping


def _six(name: str, values: Any) -> tuple[float, ...]:
    v = tuple(float(x) for x in values)
    if len(v) != 6 or any(not math.isfinite(x) or x < 0 for x in v):
        raise ValueError(f"{name} must be 6 finite non-negative values (surge, sway, heave, roll, pitch, yaw), "
                         f"got {list(values)}")
    return v


@config
class DampingConfig:
    """Viscous damping the potential-flow database cannot give, per DOF of the AUH (body frame)."""

    quadratic: tuple[float, ...] = (113.0, 113.0, 483.0, 0.0, 0.0, 1.0)
    """Quadratic drag per DOF on the velocity relative to the water, N·s²/m² (translations) and
    N·m·s²/rad² (rotations). Default: ½ρC_dA with C_d = 0.5 on the 1.0 × 0.44 m side area (surge, sway),
    C_d = 1.2 on the 0.785 m² disc (heave), 1.0 assumed (yaw); none in roll and pitch, whose damping the flume
    calibrated as the linear ratio below (env v4 assumed the disc's ½ρC_d∫|x|³dA = 10.3 there)."""
    linear: tuple[float, ...] = (0.0,) * 6
    """Linear damping per DOF, N·s/m or N·m·s/rad."""
    roll_pitch_damping_ratio: Annotated[float, Range(0.0, 2.0)] = 0.1023
    """Linear roll and pitch damping as a fraction of critical, 2ζ√((I + ΔI)K) (the study's eq. 16); default: the
    reference study's flume roll data calibrated (``auh calibrate``, docs/calibration.md; v4 assumed 0.1)."""
    wave_amplitude_m: Annotated[float, Range(0.0, 30.0, lo_open=True)] = 0.5
    """Wave amplitude at which ``auh hydro rao --config`` linearises the quadratic drag, m."""
    roll_pitch_damping_ratio_interval: tuple[float, ...] | None = None
    """A calibration's 95 % interval [low, high] of ``roll_pitch_damping_ratio`` (``auh calibrate`` writes it); the
    envs' model randomisation draws the ratio within it (:class:`auh_gym.config.ModelRandomisation`). None: unknown
    (the default here: an interval belongs to the ratio it was measured with; configs/sim/default.yaml gives the
    flume calibration's [0.084, 0.277] with its ratio)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "quadratic", _six("damping.quadratic", self.quadratic))
        object.__setattr__(self, "linear", _six("damping.linear", self.linear))
        iv = self.roll_pitch_damping_ratio_interval
        if iv is not None:
            name = "damping.roll_pitch_damping_ratio_interval"
            if not isinstance(iv, list | tuple) or len(iv) != 2:
                raise ValueError(f"{name} must be a [low, high] pair, got {iv!r}")
            lo, hi = float(iv[0]), float(iv[1])
            check_range(f"{name}[0]", lo, 0.0, self.roll_pitch_damping_ratio)
            check_range(f"{name}[1]", hi, self.roll_pitch_damping_ratio, 2.0)
            if self.roll_pitch_damping_ratio <= 0.0:
                raise ValueError(f"{name} = {[lo, hi]} needs damping.roll_pitch_damping_ratio > 0, got 0")
            object.__setattr__(self, "roll_pitch_damping_ratio_interval", (lo, hi))


@config
class CurrentConfig:
    """A uniform, steady current (ship frame)."""

    speed_m_s: Annotated[float, Range(0.0, 5.0)] = 0.0
    """Current speed, m/s."""
    direction_deg: Annotated[float, Range(-360.0, 360.0)] = 0.0
    """Direction the current flows toward, deg from the ship's x axis toward y."""


@config
class ThrusterConfig:
    """One vectoring thruster (body frame: x forward, z up, origin at the CG)."""

    position_m: tuple[float, float, float]
    """Where the thrust acts, m."""
    direction: tuple[float, float, float]
    """Horizontal thrust direction at zero vectoring angle (normalised here)."""
    max_thrust_n: Annotated[float, Range(0.0, 100000.0)] = 122.6
    """Thrust limit (both ways), N. Default: 12.5 kgf, the study's 50 kgf shared by four thrusters."""
    time_constant_s: Annotated[float, Range(0.0, 60.0, lo_open=True)] = 0.2
    """First-order lag of the thrust, s."""
    max_vector_deg: Annotated[float, Range(0.0, 180.0)] = 90.0
    """Vectoring limit: the thrust turns from ``direction`` toward +z by up to this angle (both ways), deg."""
    vector_time_constant_s: Annotated[float, Range(0.0, 60.0, lo_open=True)] = 0.3
    """First-order lag of the vectoring angle, s."""

    def __post_init__(self) -> None:
        if len(self.position_m) != 3 or len(self.direction) != 3:
            raise ValueError("thrusters[].position_m and thrusters[].direction must have 3 values each")
        d = np.asarray(self.direction, dtype=float)
        if abs(d[2]) > 1e-9 or np.linalg.norm(d) == 0:
            raise ValueError(f"thrusters[].direction = {list(self.direction)} must be horizontal and non-zero")
        object.__setattr__(self, "direction", tuple(float(v) for v in d / np.linalg.norm(d)))
        object.__setattr__(self, "position_m", tuple(float(v) for v in self.position_m))


def _default_thrusters() -> tuple[ThrusterConfig, ...]:
    """Four thrusters on the rim at 45°, 135°, 225°, 315°, pushing tangentially (counter-clockwise)."""
    out = []
    for az in (45.0, 135.0, 225.0, 315.0):
        a = math.radians(az)
        out.append(ThrusterConfig((0.45 * math.cos(a), 0.45 * math.sin(a), 0.0), (-math.sin(a), math.cos(a), 0.0)))
    return tuple(out)


@config
class BuoyancyEngineConfig:
    """One buoyancy engine: an oil bladder that changes the displaced volume (mass unchanged)."""

    position_m: tuple[float, float, float]
    """Bladder centre in the body frame, m."""
    max_volume_ml: Annotated[float, Range(0.0, 100000.0)] = 500.0
    """Volume change limit (both ways), ml."""
    max_rate_ml_s: Annotated[float, Range(0.0, 100000.0)] = 10.0
    """Rate limit of the pump, ml/s."""

    def __post_init__(self) -> None:
        if len(self.position_m) != 3:
            raise ValueError("buoyancy_engines[].position_m must have 3 values")
        object.__setattr__(self, "position_m", tuple(float(v) for v in self.position_m))


def _default_engines() -> tuple[BuoyancyEngineConfig, ...]:
    return (BuoyancyEngineConfig((0.25, 0.0, 0.0)), BuoyancyEngineConfig((-0.25, 0.0, 0.0)))


@config
class TableConfig:
    """The box of positions around the start over which the coefficients are tabulated."""

    half_width_m: Annotated[float, Range(0.0, 50.0)] = 4.0
    """Half-width of the box in x and y, m (an uncontrolled AUH drifts ~2 m in 10 min of Hs 1 m)."""
    spacing_m: Annotated[float, Range(0.05, 10.0)] = 1.0
    """Node spacing in x and y, m."""
    half_height_m: Annotated[float, Range(0.0, 10.0)] = 1.0
    """Half-height of the box in z, m (0: one depth, whose coefficients then hold at any depth)."""
    spacing_z_m: Annotated[float, Range(0.05, 10.0)] = 0.5
    """Node spacing in z, m."""
    refresh_m: Annotated[float, Range(0.0, 1.0)] = 0.1
    """The loads are re-interpolated from the table when the seakeeping reference has moved this far since the last
    time, or has left the box where they are one smooth function of position (a table cell cut by the hull box's
    planes), m. Between, they follow their gradient at the last refresh, so they change smoothly (a jump would kick
    the seakeeping layer's free translation); what is left at a refresh is second order, ≈ ½(2k·refresh_m)² of the
    ship's waves' load: 2.8 % at 3.4 rad/s, 0.1 % at the 1.6 rad/s of a 4 s sea."""
    follow_m: float = 0.01
    """Between refreshes the loads are carried along their gradient to a point that follows the seakeeping
    reference with this much play, m: it moves only when the reference is farther away (in steps of
    ``follow_step_m``; ``follow_m`` + ``follow_step_m`` < ``refresh_m``), and a refresh leaves it where it is. The
    reference keeps a trace of the wave-frequency motion (a vehicle shaken by 0.1 m at 1.2 rad/s leaves ~5 mm),
    and loads that followed it would put a mean on the linear layer's loads, as loads taken along x̄ itself do; the
    play costs ≤ 2k·follow_m of a load while the vehicle moves, 2.4 % at 3.4 rad/s and 0.5 % at 1.6 rad/s."""
    follow_step_m: float = 0.002
    """That point moves in steps of this much, m: when the reference is ``follow_m`` + ``follow_step_m`` away, it
    moves to ``follow_m`` from it. Each step is a jump of the loads of ≤ 2k·follow_step_m (0.5 % at 3.4 rad/s, a
    fifth of v3's 1 cm refreshes), and a drifting vehicle does not carry its loads at every physics step."""
    radiation_refresh_m: float = 0.5
    """A∞, the memory residues and the mean drift are re-interpolated when it has moved this far, m (they vary over
    the table's nodes, not over a wavelength, and their jumps kick nothing); at least ``refresh_m``."""

    def __post_init__(self) -> None:
        check_range("table.follow_m", self.follow_m, 0.0, self.refresh_m, hi_open=True)
        check_range("table.follow_step_m", self.follow_step_m, 0.0, self.refresh_m - self.follow_m, hi_open=True)
        check_range("table.radiation_refresh_m", self.radiation_refresh_m, self.refresh_m, 1.0)


@config
class Timing:
    """The time steps of a run: the one home of ``sim_dt_s``, ``ctrl_dt_s`` and ``wave_ramp_s``.

    :class:`SimConfig` and the environments' ``EnvConfig`` both take these keys from their YAML (the env's values
    override the simulation config's, explicitly: :meth:`SimConfig.with_timing`); both validate them here.
    """

    sim_dt_s: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 0.05
    """Physics time step, s (0.05 s: the regular-wave RAO is within 0.15 % of the 0.02 s one at every checked
    point; the memory fit, not the step, sets the model's accuracy, docs/results.md)."""
    ctrl_dt_s: float = 0.1
    """Control (and output) time step, s (an env's step); a whole multiple of ``sim_dt_s``."""
    wave_ramp_s: float = 0.0
    """Must be 0: runs and episodes start on the steady-state wave response of their start
    (:func:`hydro.sim.model.settle`), which a ramp would spoil. Kept so that older files load, with a clear error
    if they ask for a ramp."""

    def __post_init__(self) -> None:
        check_range("ctrl_dt_s", self.ctrl_dt_s, self.sim_dt_s, 60.0)
        if self.wave_ramp_s != 0.0:
            raise ValueError(f"wave_ramp_s = {self.wave_ramp_s}: runs start on the steady-state wave response, so the "
                             "waves are not ramped; allowed: 0")
        ratio = self.ctrl_dt_s / self.sim_dt_s
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(f"ctrl_dt_s = {self.ctrl_dt_s} must be a whole multiple of sim_dt_s = {self.sim_dt_s}")

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(round(self.ctrl_dt_s / self.sim_dt_s))


@config
class SimConfig(Timing):
    """Everything ``auh simulate`` needs besides the sea and the start (its time steps: :class:`Timing`)."""

    database: str = "data/hydro/default.nc"
    """Hydrodynamic database (netCDF)."""
    wave_frame_filter_s: Annotated[float, Range(0.0, 3600.0)] = 30.0
    """Not used since the two-layer model (env ids -v3): the slow position is a state, not a low-passed copy of the
    CG. Accepted so that older files load."""
    munk_filter_s: Annotated[float, Range(0.01, 3600.0)] = 5.0
    """Not used since the two-layer model: the Munk terms act on the slow layer's own velocity. Accepted so that
    older files load."""
    handover_rad_s: Annotated[float, Range(0.0, 0.5)] = 0.03
    """Natural frequency ω_h at which the seakeeping layer's free DOFs (translation, yaw: no restoring) hand their
    low-frequency motion to the manoeuvring layer, rad/s (0: never). Low-frequency loads in the linear layer
    (the slow layer's own wave-frequency motion through the waves, coefficient steps) would otherwise drift it
    without bound; the total motion is unchanged by the hand-over (docs/physics.md)."""
    handover_damping_ratio: Annotated[float, Range(0.0, 5.0)] = 1.0
    """Damping ratio ζ_h of that hand-over."""
    handover_filter_rad_s: Annotated[float, Range(0.001, 2.0)] = 0.15
    """Corner ω_L of the critically damped low-pass of ξ whose motion is handed over, rad/s: at wave frequencies
    ω ≫ ω_L the hand-over takes ≈ 2ζ_h ω_h ω_L²/ω³ of the wave-frequency motion (0.08 % at 1.2 rad/s, 1.9 % at 0.4)."""
    reference_rad_s: Annotated[float, Range(0.001, 2.0)] = 0.15
    """Bandwidth ω_s of the seakeeping reference x_s, the slow position without its wave-frequency part (what a
    controller's wave-frequency thrust adds), at which the wave loads and coefficients are taken, rad/s. Three
    low-passes of x̄ + (3/ω_s)ẋ̄: exact at constant velocity, ≈ 3ω_s²/ω² of x̄'s motion at wave frequencies ω
    (5 % at 1.2 rad/s); it would run ≈ 0.84 Δv/ω_s behind (ahead of) x̄ after a step Δv up (down) in its
    velocity, but is held within ``reference_max_offset_m``."""
    reference_max_offset_m: Annotated[float, Range(0.01, 10.0)] = 0.3
    """The seakeeping reference stays within this distance of x̄, m (its filter stages are moved back together):
    wide enough for a controller's wave-frequency shake (~0.1 m), narrow enough that a stopping vehicle's loads
    are not taken metres ahead, in the hull."""
    damping: DampingConfig = field(default_factory=DampingConfig)
    current: CurrentConfig = field(default_factory=CurrentConfig)
    thrusters: tuple[ThrusterConfig, ...] = field(default_factory=_default_thrusters)
    buoyancy_engines: tuple[BuoyancyEngineConfig, ...] = field(default_factory=_default_engines)
    table: TableConfig = field(default_factory=TableConfig)

    def __post_init__(self) -> None:
        super().__post_init__()
        if len(self.thrusters) != 4:
            raise ValueError(f"thrusters: the AUH has four vectoring thrusters, got {len(self.thrusters)}")
        if len(self.buoyancy_engines) != 2:
            raise ValueError(f"buoyancy_engines: the AUH has two, got {len(self.buoyancy_engines)}")

    def with_timing(self, timing: Timing) -> SimConfig:
        """The same config with another run's time steps (an environment's override these)."""
        return dataclasses.replace(self, sim_dt_s=timing.sim_dt_s, ctrl_dt_s=timing.ctrl_dt_s,
                                   wave_ramp_s=timing.wave_ramp_s)

    @staticmethod
    def from_dict(data: dict[str, Any]) -> SimConfig:
        """Build and validate from plain data (as read from YAML), rejecting unknown keys by name."""
        return build(SimConfig, data, "sim config")


def load_sim_config(path: str | Path) -> SimConfig:
    """Read a simulation YAML file into a validated :class:`SimConfig`."""
    return SimConfig.from_dict(read_mapping(path, "simulation config"))
