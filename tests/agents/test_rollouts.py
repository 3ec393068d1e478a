"""CI rollouts: a few seeded episodes per baseline on configs/eval/ci.yaml, held to the measured figures.

Measured 2026-12-25 (this machine, `auh evaluate --policy P --scenarios configs/eval/ci.yaml`, 3 scenarios × 2
episodes, on AUHRecovery-v6: the full 6-DOF wrench, the ship MRU, the physical DVL, the relative-rate rule): PID
success 100 %, RMS position at the station 0.59 m; LQR 100 %, 0.17 m; MPC 100 %, 0.17 m; the shipped policy
(models/ppo_recovery, retrained on AUHRecovery-v6) 100 %, 0.19 m; none touched the hull or the surface. The
asserted floors are those minus a stated margin: 25 points of success rate (one episode of the six may fail),
0.15 m of RMS position, and still no collision or breach.
"""

from __future__ import annotations

import pytest

from agents.evaluate import evaluate, load_scenarios
from agents.policies import policy_factory

MEASURED = {"pid": (1.00, 0.59), "lqr": (1.00, 0.17), "mpc": (1.00, 0.17), "models/ppo_recovery": (1.00, 0.19)}
SUCCESS_MARGIN, RMS_MARGIN_M = 0.25, 0.15


@pytest.mark.parametrize("policy", sorted(MEASURED))
def test_baseline_rollouts_are_no_worse_than_measured(policy):
    doc = evaluate(policy, policy_factory(policy)[1], load_scenarios("configs/eval/ci.yaml"), progress=False)
    success, rms = MEASURED[policy]
    o = doc["overall"]
    assert o["success_rate"] >= success - SUCCESS_MARGIN
    assert o["rms_position_m"] <= rms + RMS_MARGIN_M
    assert o["collisions"] == 0 and o["breaches"] == 0
