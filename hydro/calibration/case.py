"""A calibration case: the experiment (water, AUH, where it sits, the waves, what was measured) as YAML.

``configs/calibration/flume_table4.yaml`` describes the reference study's wave-flume roll test. A case may
name a ``base`` case it extends (deep-merged, paths relative to the case file). Every key with a unit says
it; derived quantities (the CG's depth, the nominal wave height, the flume's cross modes) are computed.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, field, fields
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import StrictBool

from hydro.bem.channel import check_off_mode, cross_mode
from hydro.bem.config import AUH_KEYS_ADDED_LATER, AUHConfig, FrequencyConfig, WaterConfig
from hydro.constants import DOF_NAMES, wavenumber
from hydro.validation import Range, build, check_range, config, deep_merge, read_mapping

ROOT = Path(__file__).resolve().parents[2]
"""The project root (shipped data paths in cases are relative to it or to the working directory)."""


@config
class FlumeConfig:
    """A wave flume's cross-section (its side walls give cross-flume standing-wave modes)."""

    width_m: Annotated[float, Range(0.0, 1000.0, lo_open=True)] = 1.8
    """Width between the side walls in m."""
    length_m: Annotated[float, Range(0.0, 100000.0, lo_open=True)] = 75.0
    """Length in m (documentation; long flumes have no longitudinal resonance in the band)."""
    wall_mode: Annotated[int, Range(1, 10)] = 1
    """Cross-flume mode n (k = nπ/width) that the side-wall effect couples to (1: first, antisymmetric)."""
    walls_in_bem: StrictBool = False
    """Whether the case's BEM has the side walls x = ±width/2 in it (by images, :mod:`hydro.bem.channel`): their
    increment, solved in the source formulation, is added to the open-water coefficients."""
    images_exact: Annotated[int, Range(1, 20)] = 2
    """Images per side solved with Capytaine's full Green function (:func:`hydro.bem.channel.image_tiers`)."""
    images_point: int = 8
    """Last image per side taken as point sources of the propagating mode; the rest in its far form."""

    def __post_init__(self) -> None:
        check_range("flume.images_point", self.images_point, self.images_exact, 200)

    def mode_omega(self, depth_m: float, g: float) -> float:
        """Angular frequency (rad/s) of cross mode ``wall_mode``: ω² = g k tanh(k h), k = nπ/width."""
        k = self.wall_mode * math.pi / self.width_m
        return math.sqrt(g * k * (math.tanh(k * depth_m) if math.isfinite(depth_m) else 1.0))


@config
class MeasurementConfig:
    """What the measurements carry and how uncertain they are when the data do not say (no ``sigma``)."""

    sigma_deg_m: Annotated[float, Range(0.0, 1000.0, lo_open=True)] = 1.0
    """Absolute standard deviation of a rotation RAO in deg/m (default: the attitude sensor's 0.05° over a
    0.05 m wave amplitude)."""
    sigma_m_m: Annotated[float, Range(0.0, 10.0, lo_open=True)] = 0.01
    """Absolute standard deviation of a translation RAO in m/m."""
    sigma_rel: Annotated[float, Range(0.0, 1.0)] = 0.05
    """Relative standard deviation (wave-height repeatability), added in quadrature."""
    transient_s: Annotated[float, Range(0.0, 100000.0)] = 0.0
    """Time at the start of a measured time series left out of the harmonic analysis, in s."""


@config
class BemConfig:
    """The case's own BEM solve (the AUH alone in the case's water) and where its coefficients are kept."""

    coefficients: str = ""
    """netCDF file of the coefficients (built on first use if missing or stale); default: the user cache."""
    frequencies: FrequencyConfig = field(default_factory=lambda: FrequencyConfig(0.8, 7.2, 65))
    """Frequencies solved (the case's own periods are added)."""
    n_profile: Annotated[int, Range(4, 200)] = 32
    """Panels along the hull's meridian."""
    n_theta: Annotated[int, Range(8, 400)] = 32
    """Panels around its axis."""


@config
class CalibrationSettings:
    """Tuning of detect → rank → fit → select (defaults are what the synthetic study was run with)."""

    alpha: Annotated[float, Range(0.0, 0.5, lo_open=True)] = 0.01
    """Significance level of the misfit test (χ² against the noise) and of adding an effect."""
    max_effects: Annotated[int, Range(1, 6)] = 3
    """Most effects named together."""
    candidates: Annotated[int, Range(1, 100)] = 8
    """Ranked candidates fitted at each step."""
    starts: Annotated[int, Range(1, 20)] = 3
    """Starts of each bounded least-squares fit."""
    bootstrap: Annotated[int, Range(0, 10000)] = 40
    """Bootstrap resamples (of conditions) for stability and confidence intervals."""
    ambiguity_delta_bic: Annotated[float, Range(0.0, 100.0)] = 2.0
    """A rival whose BIC is within this of the best is a look-alike."""
    min_stability: Annotated[float, Range(0.0, 1.0)] = 0.7
    """Fraction of bootstrap resamples in which the best must still win against its look-alikes."""
    seed: int = 0
    """Seed of the bootstrap."""


@config
class EffectSetting:
    """An effect switched on in the case's model (a corrected model lists the effects it was given)."""

    id: str
    parameters: dict[str, float]


@config
class CaseConfig:
    """One experiment, its model and the calibration settings."""

    name: str = "case"
    """Short name (file names, reports)."""
    description: str = ""
    """What the experiment was."""
    water: WaterConfig = field(default_factory=WaterConfig)
    """Water (depth finite in a flume)."""
    auh: AUHConfig = field(default_factory=AUHConfig)
    """The vehicle (reference study, Table 1)."""
    cg_above_bottom_m: float | None = None
    """Height of the AUH's CG above the bottom in m (flume); or give ``cg_depth_m``."""
    cg_depth_m: float | None = None
    """Depth of the AUH's CG below the still surface in m."""
    flume: FlumeConfig | None = None
    """The flume's cross-section; ``null`` for open water (no side-wall effect)."""
    wave_heading_deg: Annotated[float, Range(-360.0, 360.0)] = 90.0
    """Direction the waves travel toward, from the AUH's x axis toward y (90: along y, roll excited)."""
    periods_s: tuple[Annotated[float, Range(0.0, 100.0, lo_open=True)], ...] = (
        1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0)
    """Wave periods of the test in s."""
    wave_heights_m: tuple[Annotated[float, Range(0.0, 20.0, lo_open=True)], ...] = (0.1, 0.2)
    """Wave heights (crest to trough) of the test in m."""
    nominal_wave_height_m: Annotated[float, Range(0.0, 20.0, lo_open=True)] | None = None
    """Wave height assumed for rows without one (default: the mean of ``wave_heights_m``)."""
    dofs: tuple[str, ...] = ("roll",)
    """Motions measured."""
    measurement: MeasurementConfig = field(default_factory=MeasurementConfig)
    """Uncertainty assumed when the data carry none."""
    bem: BemConfig = field(default_factory=BemConfig)
    """The case's BEM solve."""
    effects: tuple[EffectSetting, ...] = ()
    """Effects already in the model (empty: the inviscid potential-flow model)."""
    calibration: CalibrationSettings = field(default_factory=CalibrationSettings)
    """Algorithm settings."""
    source: str = ""
    """File the case was read from (set by :func:`load_case`)."""

    def __post_init__(self) -> None:
        if (self.cg_above_bottom_m is None) == (self.cg_depth_m is None):
            raise ValueError("give exactly one of cg_above_bottom_m (flume) and cg_depth_m (open water), got "
                             f"cg_above_bottom_m = {self.cg_above_bottom_m}, cg_depth_m = {self.cg_depth_m}")
        if self.cg_above_bottom_m is not None and not math.isfinite(self.water.depth_m):
            raise ValueError("cg_above_bottom_m needs a finite water.depth_m")
        z = self.z_cg
        half = 0.5 * self.auh.height_m
        bottom = -self.water.depth_m
        if not (bottom + half < z < -half):
            raise ValueError(f"AUH CG at z = {z:g} m: the hull (half height {half:g} m) must lie between the bottom "
                             f"({bottom:g} m) and the surface; allowed z in ({bottom + half:g}, {-half:g}) m")
        for name in ("periods_s", "wave_heights_m", "dofs"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if not self.periods_s:
            raise ValueError("periods_s must list at least one period")
        if not self.wave_heights_m:
            raise ValueError("wave_heights_m must list at least one wave height")
        if self.flume is not None and self.flume.walls_in_bem and abs(math.sin(self.heading)) < 1.0 - 1e-9:
            raise ValueError(f"wave_heading_deg = {self.wave_heading_deg}: with flume.walls_in_bem the waves must run "
                             "along the flume, between its walls x = ±width/2; allowed: 90 or -90")
        bad = [d for d in self.dofs if d not in DOF_NAMES]
        if bad or not self.dofs:
            raise ValueError(f"dofs = {list(self.dofs)}: unknown {bad}; allowed: {list(DOF_NAMES)}")

    @property
    def z_cg(self) -> float:
        """The AUH CG's z in m (z up, still surface at 0)."""
        if self.cg_depth_m is not None:
            return -float(self.cg_depth_m)
        return -self.water.depth_m + float(self.cg_above_bottom_m or 0.0)

    @property
    def heading(self) -> float:
        """Wave heading in rad."""
        return math.radians(self.wave_heading_deg)

    @property
    def wave_height_nominal(self) -> float:
        """Wave height (m) of rows that do not give one."""
        if self.nominal_wave_height_m is not None:
            return float(self.nominal_wave_height_m)
        return float(np.mean(self.wave_heights_m))

    @property
    def wall_omega(self) -> float | None:
        """Angular frequency of the flume's coupled cross mode (rad/s), or None in open water."""
        if self.flume is None:
            return None
        return self.flume.mode_omega(self.water.depth_m, self.water.g_m_s2)

    def bem_omegas(self) -> np.ndarray:
        """Frequencies the BEM solves (rad/s): the configured grid and the case's periods, sorted.

        With the walls in the BEM, grid frequencies at a cross-flume mode (k W within
        :data:`hydro.bem.channel.MODE_GUARD` of a multiple of π, where potential flow in a channel has no finite
        answer) are left out; a period of the case there is refused.
        """
        own = 2.0 * math.pi / np.asarray(self.periods_s)
        grid = np.asarray(self.bem.frequencies.omegas, dtype=float)
        if self.flume is not None and self.flume.walls_in_bem:

            width = self.flume.width_m
            grid = grid[[not cross_mode(wave_number(self, float(w)), width) for w in grid]]
            for t, w in zip(self.periods_s, own, strict=True):
                try:
                    check_off_mode(wave_number(self, float(w)), width)
                except ValueError as err:
                    raise ValueError(f"periods_s: {t} s: {err}") from None
        return np.unique(np.round(np.concatenate([grid, own]), 12))

    def bem_sha256(self) -> str:
        """Hash of everything the BEM coefficients depend on (a stale coefficient file is rebuilt)."""
        auh = asdict(self.auh) | {"n_profile": self.bem.n_profile, "n_theta": self.bem.n_theta}
        for key in AUH_KEYS_ADDED_LATER:  # unset, they leave earlier files valid
            if auh.get(key) is None:
                auh.pop(key, None)
        d = {"water": {k: (str(v) if isinstance(v, float) and math.isinf(v) else v)
                       for k, v in asdict(self.water).items()},
             "auh": auh, "z_cg": round(self.z_cg, 12), "heading": round(self.heading, 12),
             "omegas": [round(float(w), 10) for w in self.bem_omegas()]}
        if self.flume is not None and self.flume.walls_in_bem:  # (absent otherwise: earlier files stay valid)
            d["walls"] = {"width_m": self.flume.width_m, "images_exact": self.flume.images_exact,
                          "images_point": self.flume.images_point, "scheme": 1}
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()

    def to_dict(self) -> dict[str, Any]:
        """Plain data (YAML-writable) of the case, ``source`` left out."""
        d = asdict(self)
        d.pop("source")
        d["effects"] = [{"id": e.id, "parameters": dict(e.parameters)} for e in self.effects]
        d["water"]["depth_m"] = float(self.water.depth_m) if math.isfinite(self.water.depth_m) else ".inf"
        for k in ("periods_s", "wave_heights_m", "dofs"):
            d[k] = list(d[k])
        return d


def case_from_dict(data: dict[str, Any], source: str = "") -> CaseConfig:
    """Build and validate a case from plain data (unknown keys are named)."""
    data = dict(data)
    if "source" in data:  # set from the file read, never written
        known = sorted({f.name for f in fields(CaseConfig)} - {"source"})
        raise ValueError(f"calibration case: unknown key(s) ['source']; allowed keys are {known}")
    if "effects" in data:  # {id, parameters} each; no parameters: none
        items = []
        for i, e in enumerate(data["effects"] or []):
            if not isinstance(e, dict) or set(e) - {"id", "parameters"} or "id" not in e:
                raise ValueError(f"effects[{i}] must be {{id, parameters}}, got {e!r}")
            params = {str(n): x for n, x in (e.get("parameters") or {}).items()}
            items.append({"id": str(e["id"]), "parameters": params})
        data["effects"] = items
    return build(CaseConfig, {**data, "source": source}, "calibration case")


def load_case(path: str | Path) -> CaseConfig:
    """Read a case YAML (following ``base:`` files, relative to the case's folder) and validate it."""
    p = Path(path)
    data = read_mapping(p, "calibration case")
    seen = {p.resolve()}
    while "base" in data:
        bp = (p.parent / str(data.pop("base"))).resolve()
        if bp in seen or not bp.is_file():
            raise ValueError(f"{p}: base case {bp} is missing or circular")
        seen.add(bp)
        data = deep_merge(read_mapping(bp, "base case"), data)  # the base's own ``base`` is followed next
        p = bp
    return case_from_dict(data, source=str(path))


def resolve_path(path: str) -> Path:
    """A data path from a case: as given if it exists (or is absolute), else relative to the project root."""
    p = Path(path)
    return p if p.is_absolute() or p.exists() else ROOT / p


def wave_number(case: CaseConfig, omega: float) -> float:
    """Wavenumber (rad/m) in the case's water."""
    return wavenumber(omega, case.water.depth_m, case.water.g_m_s2)
