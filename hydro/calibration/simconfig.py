"""The calibration's result carried into the simulator: ``DIR/sim_config.yaml`` (written by ``auh calibrate``).

The default simulation config (``configs/sim/default.yaml``) with the damping the calibration named put in its
place: roll (and, the AUH being a body of revolution, pitch) linear damping as a fraction of critical, the
study's eq. 16, and quadratic roll and pitch drag. A damping ratio is what carries from the flume to the sea (the
critical damping itself changes with the water's depth, through the added inertia). Effects of the vehicle's
mass properties (inertia, BG, free-flooding water) belong to its hydrodynamic database and effects of the
measurement (wave gauge, attitude sensor) to no simulator: they are listed in the file's header, not carried.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from hydro.calibration.case import ROOT
from hydro.sim.config import SimConfig

DEFAULT_SIM_CONFIG = ROOT / "configs" / "sim" / "default.yaml"
"""The simulation config the calibrated one starts from."""
CARRIED = {"roll_linear_damping", "pitch_linear_damping", "roll_quadratic_damping", "pitch_quadratic_damping"}
"""Effects the simulator takes."""
_MASS = "a mass property of the vehicle: its hydrodynamic database's (auh: in configs/hydro/)"
_MEASURE = "the measurement's, not the vehicle's"
_FLUME = "the flume's, not the sea's"
NOT_CARRIED = {"roll_inertia": _MASS, "pitch_inertia": _MASS, "heave_inertia": _MASS, "restoring_bg": _MASS,
               "mass_buoyancy": _MASS, "free_flooding_volume": _MASS, "wave_height_error": _MEASURE,
               "attitude_sensor_lag": _MEASURE, "attitude_sensor_bias": _MEASURE,
               "attitude_accel_contamination": _MEASURE, "flume_side_wall": _FLUME}
"""Why an effect is not carried, by id."""
EXPERIMENT = {k for k, why in NOT_CARRIED.items() if why in (_MEASURE, _FLUME)}
"""Effects of the experiment (its instruments, its flume), not of the vehicle: they belong with the measured data."""


def calibrated_sim_config(result: dict[str, Any], base: Path = DEFAULT_SIM_CONFIG) -> tuple[dict[str, Any], list[str]]:
    """The simulation config (plain data, validated) with the calibrated damping, and the header's lines.

    ``result``: :func:`hydro.calibration.fit.calibrate`'s (its ``effects``). What the calibration fitted replaces
    the default's roll and pitch damping as a whole: with a quadratic damping named and no linear one, the linear
    ratio is set to zero, and with a linear one named and no quadratic one, the quadratic roll and pitch drag: the
    data were explained without it (the case's model held no other damping).
    """
    out = yaml.safe_load(Path(base).read_text()) or {}
    damping = out.setdefault("damping", {})
    named = {e["id"]: e for e in result.get("effects", [])}
    lines: list[str] = []
    ratios = [named[i]["parameters"]["damping_ratio"] for i in ("roll_linear_damping", "pitch_linear_damping")
              if i in named]
    quad = {i: named[i]["parameters"]["coefficient"] for i in ("roll_quadratic_damping", "pitch_quadratic_damping")
            if i in named}
    if ratios:
        old = damping.get("roll_pitch_damping_ratio")
        damping["roll_pitch_damping_ratio"] = float(ratios[0])
        src = "roll_linear_damping" if "roll_linear_damping" in named else "pitch_linear_damping"
        ci = named[src]["ci"].get("damping_ratio")
        lines.append(f"damping.roll_pitch_damping_ratio: {ratios[0]:.4g} (was {old}) from {src}"
                     + (f", 95 % interval [{ci[0]:.3g}, {ci[1]:.3g}]" if ci else ""))
        if ci and ci[0] <= ratios[0] <= ci[1]:  # the envs' randomisation draws within it
            damping["roll_pitch_damping_ratio_interval"] = [float(ci[0]), float(ci[1])]
        else:
            damping.pop("roll_pitch_damping_ratio_interval", None)
    elif quad:
        damping["roll_pitch_damping_ratio"] = 0.0
        damping.pop("roll_pitch_damping_ratio_interval", None)
        lines.append("damping.roll_pitch_damping_ratio: 0 (the data were explained by quadratic damping alone)")
    q = list(damping.get("quadratic", [0.0] * 6))
    if quad:
        roll = float(quad.get("roll_quadratic_damping", quad.get("pitch_quadratic_damping", 0.0)))
        pitch = float(quad.get("pitch_quadratic_damping", roll))
        lines.append(f"damping.quadratic[3:5]: {roll:.4g}, {pitch:.4g} N m s^2/rad^2 from "
                     + ", ".join(sorted(quad)))
    elif ratios:
        roll = pitch = 0.0
        if q[3] or q[4]:
            lines.append(f"damping.quadratic[3:5]: 0, 0 (was {q[3]:g}, {q[4]:g}: the data were explained by linear "
                         "damping alone)")
    if quad or ratios:
        q[3], q[4] = roll, pitch
        damping["quadratic"] = q
    for e in result.get("effects", []):
        if e["id"] not in CARRIED:
            why = NOT_CARRIED.get(e["id"], "not a simulation parameter")
            params = ", ".join(f"{k} = {v:.4g}" for k, v in e["parameters"].items())
            lines.append(f"not carried: {e['id']} ({params}): {why}")
    if not lines:
        lines.append("nothing named: the default as it is")
    SimConfig.from_dict(copy.deepcopy(out))  # refuse to write what the simulator would refuse to read
    return out, lines


def sim_config_text(result: dict[str, Any], case_name: str, data_files: list[str], created: str) -> str:
    """``DIR/sim_config.yaml``'s text: a provenance header, then the config."""
    cfg, lines = calibrated_sim_config(result)
    head = [f"# Simulation config calibrated by `auh calibrate` on {created[:10]}: case {case_name}, data "
            f"{', '.join(data_files)}, verdict {result.get('verdict')}.",
            f"# The default ({DEFAULT_SIM_CONFIG.relative_to(ROOT)}) with:"]
    head += [f"#   {line}" for line in lines]
    head.append("# Use: auh simulate --config THIS, auh hydro rao --config THIS, envs: sim_config: THIS.")
    return "\n".join(head) + "\n" + yaml.safe_dump(cfg, sort_keys=False, allow_unicode=True)
