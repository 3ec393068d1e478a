"""Named reward terms, weighted in one place (:class:`auh_gym.config.RewardConfig`).

Each step's reward is Σ_k w_k · term_k over :data:`TERMS`; every weighted term is reported in ``info`` as
``reward_<name>`` (and the terms come from the true state: the reward is the task's, not the sensors').

======================  ==================================================================================
term                    value per step (before its weight)
======================  ==================================================================================
``progress``            distance to the (moving) station at the last step minus now, m
``distance``            −distance to the station, m
``station_motion``      −(|velocity relative to the station| + rate_weight_s·|angular rate relative to the
                        ship's|) within ``motion_radius_m`` of the station, else 0
``energy``              −Σ_i (thrust_i / max thrust)²
``safety``              −(hull intrusion + surface intrusion), each max(0, 1 − clearance / safety_margin_m)
``success``             1 at the step the hold succeeds
``failure``             −1 at a collision, breach, leaving the area or a non-finite state
======================  ==================================================================================
"""

from __future__ import annotations

import numpy as np

from auh_gym.config import RewardConfig
from hydro.sim.jit import hot, record

TERMS = ("progress", "distance", "station_motion", "energy", "safety", "success", "failure")
"""The reward terms, in the order of the kernel's output."""


def weights(cfg: RewardConfig) -> np.ndarray:
    """The weights of :data:`TERMS`, in order."""
    return np.array([float(getattr(cfg, name)) for name in TERMS])


SHAPING = np.dtype([("motion_radius_m", "f8"), ("safety_margin_m", "f8"), ("rate_weight_s", "f8")], align=True)
"""The shaping constants the kernel needs (:class:`auh_gym.config.RewardConfig`'s), by name."""


def shaping(cfg: RewardConfig) -> np.ndarray:
    """The shaping constants of ``cfg``: a (1,) record of :data:`SHAPING`."""
    return record(SHAPING, motion_radius_m=cfg.motion_radius_m, safety_margin_m=cfg.safety_margin_m,
                  rate_weight_s=cfg.rate_weight_s)


@hot()
def reward_terms(shape, d_prev, d, rel_speed, rate, thrust_frac_sq, hull_clear, surf_clear, success, failure, out):
    """Fill ``out`` (len(TERMS),) with the unweighted terms of one step."""
    out[0] = d_prev - d
    out[1] = -d
    out[2] = -(rel_speed + shape[0].rate_weight_s * rate) if d < shape[0].motion_radius_m else 0.0
    out[3] = -thrust_frac_sq
    margin = shape[0].safety_margin_m
    out[4] = -(max(0.0, 1.0 - hull_clear / margin) + max(0.0, 1.0 - surf_clear / margin)) if margin > 0 else 0.0
    out[5] = 1.0 if success else 0.0
    out[6] = -1.0 if failure else 0.0
