"""`auh evaluate --backend ray`: the same results document as the local run for the same seeds."""

from __future__ import annotations

import json
import pickle

import pytest

from agents.cli import main
from agents.evaluate import evaluate, load_scenarios, plan_rollouts
from agents.policies import PolicyMaker, policy_factory
from tests.faults import FailOnce

SCENARIOS = """
env_id: auh_gym/AUHRecovery-v6
episodes: 3
seed: 11
scenarios:
  - name: calm
    options: {hs_m: 0.0, tp_s: 6.0, current_speed_m_s: 0.0, start_m: [3.0, -10.0, -2.0]}
    overrides: {time_limit_s: 30.0}
  - name: beam_sea
    options: {hs_m: 0.5, tp_s: 5.0, heading_deg: 90.0, start_m: [3.0, -10.0, -2.0]}
    overrides: {time_limit_s: 30.0}
"""


@pytest.fixture(scope="module")
def scen(tmp_path_factory):  # type: ignore[no-untyped-def]
    p = tmp_path_factory.mktemp("scen") / "short.yaml"
    p.write_text(SCENARIOS)
    return load_scenarios(p)


def _same(a: dict, b: dict) -> None:  # type: ignore[type-arg]
    a, b = dict(a), dict(b)
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


# The trained policy's case is the default run's longest test (~2 min: torch and the policy in every worker); it
# runs with `make test-slow`, the LQR's keeps Ray = local in the default run (the 15-minute budget, cold 17 min).
@pytest.mark.parametrize("policy", ["lqr", pytest.param("models/ppo_recovery", marks=pytest.mark.slow)])
def test_ray_evaluation_equals_the_local_one(policy, scen, ray_local):
    name, make = policy_factory(policy)
    local = evaluate(name, make, scen, progress=False)
    remote = evaluate(name, make, scen, progress=False, backend="ray")
    _same(local, remote)
    assert [e["seed"] for e in remote["scenarios"]["beam_sea"]["per_episode"]] == [11, 12, 13]
    # chunks of episodes: the same on both backends (a trained policy sees batches of another size than in
    # whole-scenario units, so only the same chunking promises the same round-off)
    _same(evaluate(name, make, scen, progress=False, chunk_episodes=2),
          evaluate(name, make, scen, progress=False, chunk_episodes=2, backend="ray"))


def test_a_failing_unit_is_retried(scen, tmp_path, ray_local):
    name, make = policy_factory("pid")
    fault = FailOnce(str(tmp_path / "fail"), make)
    _same(evaluate(name, make, scen, progress=False),
          evaluate(name, fault, scen, progress=False, backend="ray", chunk_episodes=1, max_retries=1))
    assert fault.attempts() == 7  # 2 scenarios × 3 one-episode units, one of them twice


def test_units_cover_every_episode_once(scen):
    units = plan_rollouts(scen, 5, 100, chunk_episodes=2)
    assert [(u.scenario.name, u.first, u.count) for u in units] == [
        ("calm", 0, 2), ("calm", 2, 2), ("calm", 4, 1), ("beam_sea", 0, 2), ("beam_sea", 2, 2), ("beam_sea", 4, 1)]
    assert len(plan_rollouts(scen, 5, 100)) == 2
    with pytest.raises(ValueError, match="chunk_episodes = 0; allowed: ≥ 1"):
        plan_rollouts(scen, 5, 100, chunk_episodes=0)


def test_a_trained_policy_travels_with_its_files(tmp_path):
    _, make = policy_factory("models/ppo_recovery")
    clone = pickle.loads(pickle.dumps(make))
    assert clone.policy is None
    assert {"ppo_recovery/model.zip", "ppo_recovery/vecnormalize.pkl", "ppo_recovery/config.yml"} <= set(clone.files)
    import gymnasium as gym
    import numpy as np

    import auh_gym  # noqa: F401

    vec = gym.make_vec("auh_gym/AUHRecovery-v6", num_envs=3)
    obs, _ = vec.reset(seed=0)
    here, there = make(vec), clone(vec)  # a residual policy: each builds its base controller for the env
    assert np.array_equal(here.predict(obs)[0], there.predict(obs)[0])
    vec.close()
    assert there.path != here.path  # unpacked into its own folder
    assert pickle.loads(pickle.dumps(PolicyMaker("pid"))).files is None  # a baseline carries nothing


def test_evaluate_command_with_the_ray_backend(tmp_path, scen, ray_local):
    out_l, out_r = tmp_path / "local.json", tmp_path / "ray.json"
    args = ["evaluate", "--policy", "pid", "--scenarios", scen.path, "--episodes", "2", "--no-progress"]
    assert main([*args, "--out", str(out_l)]) == 0
    assert main([*args, "--out", str(out_r), "--backend", "ray", "--chunk-episodes", "1"]) == 0
    _same(json.loads(out_l.read_text()), json.loads(out_r.read_text()))  # PID acts on each row alone
