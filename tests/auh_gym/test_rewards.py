"""The reward terms, each against its definition."""

from __future__ import annotations

import numpy as np
import pytest

from auh_gym import rewards
from auh_gym.config import RewardConfig


def _terms(**kw: float) -> dict[str, float]:
    args = dict(d_prev=5.0, d=4.5, rel_speed=0.3, rate=0.1, thrust_frac_sq=0.8, hull_clear=2.0, surf_clear=3.0,
                success=False, failure=False)
    args.update(kw)
    out = np.zeros(len(rewards.TERMS))
    rewards.reward_terms(rewards.shaping(RewardConfig()), *args.values(), out)
    return dict(zip(rewards.TERMS, out.tolist(), strict=True))


def test_far_from_the_station_only_progress_distance_and_energy_count():
    t = _terms()
    assert t["progress"] == pytest.approx(0.5) and t["distance"] == -4.5 and t["energy"] == -0.8
    assert t["station_motion"] == 0.0 and t["safety"] == 0.0 and t["success"] == 0.0 and t["failure"] == 0.0


def test_near_the_station_its_relative_motion_is_penalised():
    cfg = RewardConfig()
    t = _terms(d_prev=1.0, d=1.0)
    assert t["station_motion"] == pytest.approx(-(0.3 + cfg.rate_weight_s * 0.1))


def test_the_safety_term_grows_linearly_inside_the_margin():
    margin = RewardConfig().safety_margin_m
    assert _terms(hull_clear=margin)["safety"] == 0.0
    assert _terms(hull_clear=0.5 * margin)["safety"] == pytest.approx(-0.5)
    assert _terms(hull_clear=0.25 * margin, surf_clear=0.5 * margin)["safety"] == pytest.approx(-1.25)


def test_success_and_failure_are_unit_events_and_weights_come_from_the_config():
    assert _terms(success=True)["success"] == 1.0 and _terms(failure=True)["failure"] == -1.0
    w = rewards.weights(RewardConfig(progress=2.0, success=50.0))
    assert w[rewards.TERMS.index("progress")] == 2.0 and w[rewards.TERMS.index("success")] == 50.0
