"""Training smoke runs (each algorithm runs, saves, reloads and predicts), resume, bad input, RL Zoo."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.cli import main
from agents.policies import TrainedPolicy, policy_factory
from agents.train import load_hyperparams

ROOT = Path(__file__).resolve().parents[2]
ENV = "auh_gym/AUHStationKeep-v6"
SMALL = {
    "ppo": {"policy": "MlpPolicy", "n_envs": 2, "n_timesteps": 1024, "normalize": True, "n_steps": 256,
            "batch_size": 128, "n_epochs": 2, "policy_kwargs": {"net_arch": [32, 32]}},
    "sac": {"policy": "MlpPolicy", "n_envs": 2, "n_timesteps": 600, "normalize": True, "learning_starts": 200,
            "batch_size": 64, "buffer_size": 5000, "policy_kwargs": {"net_arch": [32, 32]}},
    "td3": {"policy": "MlpPolicy", "n_envs": 2, "n_timesteps": 600, "normalize": False, "learning_starts": 200,
            "batch_size": 64, "buffer_size": 5000, "noise_type": "normal", "noise_std": 0.1,
            "policy_kwargs": {"net_arch": [32, 32]}},
}


def _conf(tmp_path: Path, algo: str) -> Path:
    p = tmp_path / f"{algo}.yml"
    p.write_text(yaml.safe_dump({ENV: SMALL[algo]}))
    return p


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_a_short_training_run_saves_reloads_and_predicts(algo, tmp_path):
    run = tmp_path / "run"
    assert main(["train", "--algo", algo, "--config", str(_conf(tmp_path, algo)), "--env-id", ENV, "--out", str(run),
                 "--eval-every", "400", "--eval-episodes", "2", "--checkpoint-every", "400", "--no-progress"]) == 0
    for name in ("config.yml", "command.txt", "versions.json", "model.zip", "monitor.csv", "training_curve.png"):
        assert (run / name).is_file(), name
    assert list((run / "checkpoints").glob("model_*_steps.zip")) and list((run / "tb").iterdir())
    assert (run / "best" / "best_model.zip").is_file() and (run / "eval" / "evaluations.npz").is_file()
    assert (run / "vecnormalize.pkl").is_file() == SMALL[algo]["normalize"]
    cfg = yaml.safe_load((run / "config.yml").read_text())
    assert cfg["algo"] == algo and cfg["hyperparams"]["n_envs"] == 2
    pol = TrainedPolicy(run)
    obs = np.zeros((3, pol.n_obs), np.float32)
    act, _ = pol.predict(obs, deterministic=True)
    assert act.shape == (3, 7) and np.all(np.abs(act) <= 1.0)
    name, make = policy_factory(str(run))
    assert name.startswith(algo) and make(None) is not None


def test_resume_continues_the_run(tmp_path):
    run = tmp_path / "run"
    conf = _conf(tmp_path, "ppo")
    base = ["--algo", "ppo", "--config", str(conf), "--env-id", ENV, "--eval-every", "100000", "--no-progress"]
    assert main(["train", *base, "--out", str(run)]) == 0
    first = (run / "model.zip").stat().st_mtime_ns
    assert main(["train", "--algo", "ppo", "--resume", str(run), "--timesteps", "512", "--no-progress"]) == 0
    assert (run / "model.zip").stat().st_mtime_ns > first
    assert len((run / "command.txt").read_text().splitlines()) == 2
    with pytest.raises(ValueError, match="ppo run"):
        from agents.train import TrainArgs, train

        train(TrainArgs(algo="sac", resume=str(run), progress=False))


def test_bad_training_input_is_named(tmp_path, capsys):
    bad = tmp_path / "bad.yml"
    bad.write_text(yaml.safe_dump({ENV: {**SMALL["ppo"], "learning_rat": 1e-3}}))
    with pytest.raises(ValueError, match="learning_rat"):
        load_hyperparams("ppo", ENV, bad)
    with pytest.raises(ValueError, match="no hyperparameters for env id"):
        load_hyperparams("ppo", "auh_gym/Nope-v0", bad)
    with pytest.raises(ValueError, match="algo"):
        load_hyperparams("a2c", ENV, bad)
    assert main(["train", "--algo", "ppo", "--resume", str(tmp_path / "nothing"), "--no-progress"]) == 2
    assert "config.yml" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["train", "--algo", "dqn"])


def test_an_incompatible_or_missing_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no model"):
        TrainedPolicy(tmp_path)
    junk = tmp_path / "model.zip"
    junk.write_bytes(b"not a model")
    with pytest.raises(ValueError, match="not a loadable SB3 model"):
        TrainedPolicy(junk)


def test_shipped_configs_are_valid_for_every_registered_env():
    from auh_gym import ENV_IDS

    for algo in ("ppo", "sac", "td3"):
        for env_id in ENV_IDS:
            hp = load_hyperparams(algo, env_id)
            assert hp["n_timesteps"] > 0 and hp["n_envs"] >= 1


def test_rl_zoo_trains_the_env_from_the_committed_config(tmp_path):
    """The issue's command, with the committed ``configs/agents/ppo.yml`` and a short budget."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    res = subprocess.run([sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "auh_gym/AUHRecovery-v6",
                          "--gym-packages", "auh_gym", "-conf", "configs/agents/ppo.yml", "-n", "512",
                          "-params", "n_envs:2", "batch_size:128", "--log-folder", str(tmp_path / "logs"),
                          "--seed", "0", "--eval-freq", "-1", "--save-freq", "-1"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT, env=env)
    assert res.returncode == 0, res.stderr[-2000:]
    assert list((tmp_path / "logs" / "ppo").glob("*/*.zip"))


def test_a_residual_policy_trains_and_predicts_base_plus_correction(tmp_path):
    conf = tmp_path / "res.yml"
    conf.write_text(yaml.safe_dump({ENV: {**SMALL["ppo"], "residual": {"base": "lqr", "scale": 0.3}}}))
    run = tmp_path / "run"
    assert main(["train", "--algo", "ppo", "--config", str(conf), "--env-id", ENV, "--out", str(run),
                 "--eval-every", "100000", "--no-progress"]) == 0
    import gymnasium as gym

    from agents.baselines import EnvFacts, LQRPolicy

    env = gym.make(ENV)
    obs, _ = env.reset(seed=0)
    pol = TrainedPolicy(run).bind(env)
    base = LQRPolicy(EnvFacts.of(env))
    a, _ = pol.predict(obs, episode_start=np.array([True]))
    b, _ = base.predict(obs, episode_start=np.array([True]))
    assert a.shape == (7,) and 0.0 < np.max(np.abs(a - b)) <= 0.3 * 1.0 + 1e-6  # a bounded correction
    with pytest.raises(ValueError, match="bind"):
        TrainedPolicy(run).predict(obs)
    bad = tmp_path / "bad.yml"
    bad.write_text(yaml.safe_dump({ENV: {**SMALL["ppo"], "residual": {"base": "mpc"}}}))
    assert main(["train", "--algo", "ppo", "--config", str(bad), "--env-id", ENV, "--out", str(tmp_path / "r2"),
                 "--no-progress"]) == 2
