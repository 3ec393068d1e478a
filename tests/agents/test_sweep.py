"""`auh sweep`: grid × seeds trained and evaluated, the same on Ray as locally, resumable, one leaderboard."""

from __future__ import annotations

import csv
import json

import pytest
import yaml

from agents.cli import main
from agents.evaluate import METRICS
from agents.sweep import parse_grid, plan_trials

ENV = "auh_gym/AUHStationKeep-v6"
PPO = {"policy": "MlpPolicy", "n_envs": 2, "n_timesteps": 256, "normalize": True, "n_steps": 64, "batch_size": 64,
       "n_epochs": 1, "policy_kwargs": {"net_arch": [16, 16]}}
SCENARIOS = {"env_id": ENV, "episodes": 2, "seed": 7,
             "scenarios": [{"name": "short", "options": {"hs_m": 0.5, "tp_s": 5.0},
                            "overrides": {"time_limit_s": 15.0}}]}


@pytest.fixture(scope="module")
def files(tmp_path_factory):  # type: ignore[no-untyped-def]
    d = tmp_path_factory.mktemp("sweep")
    (d / "ppo.yml").write_text(yaml.safe_dump({ENV: PPO}))
    (d / "scen.yaml").write_text(yaml.safe_dump(SCENARIOS))
    return d


def _args(files, out, *extra):  # type: ignore[no-untyped-def]
    return ["sweep", "--algo", "ppo", "--config", str(files / "ppo.yml"), "--env-id", ENV, "--seeds", "0", "1",
            "--grid", "learning_rate=1e-3,3e-4", "--scenarios", str(files / "scen.yaml"), "--eval-every", "128",
            "--eval-episodes", "1", "--out", str(out), "--no-progress", *extra]


@pytest.fixture(scope="module")
def local_sweep(files):  # type: ignore[no-untyped-def]
    out = files / "local"
    assert main(_args(files, out, "--jobs", "2")) == 0
    return out


def test_sweep_files_and_leaderboard(local_sweep):
    doc = json.loads((local_sweep / "sweep.json").read_text())
    assert {"algo", "env_id", "grid_keys", "backend", "trials", "by_params", "scenario_file"} <= set(doc)
    assert [t["trial"] for t in doc["trials"]] == ["ppo_g00_seed0", "ppo_g00_seed1", "ppo_g01_seed0", "ppo_g01_seed1"]
    assert [t["params"] for t in doc["trials"]][::2] == [{"learning_rate": 0.001}, {"learning_rate": 0.0003}]
    assert len(doc["by_params"]) == 2 and all(b["metrics"]["success_rate"]["n"] == 2 for b in doc["by_params"])
    rows = list(csv.DictReader((local_sweep / "sweep.csv").open()))
    assert list(rows[0]) == ["trial", "seed", "learning_rate", *METRICS, "train_seconds"] and len(rows) == 4
    for r in doc["trials"]:
        folder = local_sweep / "trials" / r["trial"]
        ev = json.loads((folder / "eval.json").read_text())
        assert ev["overall"] == r["overall"] and ev["seed"] == 7 and ev["episodes"] == 2
        hp = yaml.safe_load((folder / "config.yml").read_text())["hyperparams"]
        assert hp["learning_rate"] == r["params"]["learning_rate"] and hp["n_steps"] == 64  # grid over the config
        assert (folder / "model.zip").is_file() and (folder / "best" / "best_model.zip").is_file()
        assert not (folder / "tb").exists()
    md = (local_sweep / "sweep.md").read_text()
    assert "ppo[learning_rate=0.001] seed 1" in md and "learning_rate=0.0003 | 2 |" in md
    assert (local_sweep / "success_rate.png").is_file() or list(local_sweep.glob("*.png"))


def test_ray_sweep_equals_the_local_one(files, local_sweep, ray_local):
    out = files / "ray"
    assert main(_args(files, out, "--backend", "ray")) == 0
    a = json.loads((local_sweep / "sweep.json").read_text())
    b = json.loads((out / "sweep.json").read_text())
    assert b["backend"] == "ray"
    assert [(t["trial"], t["overall"]) for t in a["trials"]] == [(t["trial"], t["overall"]) for t in b["trials"]]


def test_a_stopped_sweep_resumes(files, local_sweep, tmp_path):
    import shutil

    out = tmp_path / "resumed"
    shutil.copytree(local_sweep, out)
    shutil.rmtree(out / "trials" / "ppo_g01_seed0")
    kept = {p.name: (p / "eval.json").stat().st_mtime_ns for p in (out / "trials").iterdir()}
    assert main(_args(files, out)) == 0
    after = {p.name: (p / "eval.json").stat().st_mtime_ns for p in (out / "trials").iterdir()}
    assert after.keys() == kept.keys() | {"ppo_g01_seed0"}
    assert all(after[k] == v for k, v in kept.items())  # the finished trials were not run again
    again = json.loads((out / "sweep.json").read_text())["trials"]
    first = json.loads((local_sweep / "sweep.json").read_text())["trials"]
    assert [(t["trial"], t["params"], t["overall"]) for t in again] == \
        [(t["trial"], t["params"], t["overall"]) for t in first]  # the rerun trial, in one process, the same
    assert all(t["run"].startswith(str(out)) for t in again)
    # the same folder with another grid is refused, not mixed
    other = _args(files, out)
    other[other.index("learning_rate=1e-3,3e-4")] = "learning_rate=1e-2,3e-4"
    assert main(other) == 2


def test_grid_parsing():
    assert parse_grid(["learning_rate=1e-3,3e-4", "n_steps=[64, 128]", "policy_kwargs.net_arch=[[8],[16,16]]"]) == {
        "learning_rate": [0.001, 0.0003], "n_steps": [64, 128], "policy_kwargs.net_arch": [[8], [16, 16]]}
    assert parse_grid(["normalize=true,false"]) == {"normalize": [True, False]}
    for bad, match in [("learning_rate", "allowed: KEY=V1,V2"), ("=1,2", "allowed: KEY=V1,V2"),
                       ("n_steps=[]", "needs one or more values"), ("n_steps=[1,", "not YAML")]:
        with pytest.raises(ValueError, match=match):
            parse_grid([bad])
    with pytest.raises(ValueError, match="'gamma' appears twice"):
        parse_grid(["gamma=0.9", "gamma=0.99"])


def test_trials_are_checked_before_anything_runs(files):
    conf = str(files / "ppo.yml")
    trials = plan_trials("ppo", [0, 1], {"gamma": [0.9, 0.99], "n_epochs": [1, 2]}, env_id=ENV, config=conf)
    assert len(trials) == 8 and len({t.name for t in trials}) == 8
    assert trials[-1].label == "ppo[gamma=0.99,n_epochs=2] seed 1"
    with pytest.raises(ValueError, match="unknown key 'learnin_rate' for ppo"):
        plan_trials("ppo", [0], {"learnin_rate": [1e-3]}, env_id=ENV, config=conf)
    with pytest.raises(ValueError, match="a seed appears twice"):
        plan_trials("ppo", [0, 0], {}, env_id=ENV, config=conf)
    with pytest.raises(ValueError, match="torch_threads = 0"):
        plan_trials("ppo", [0], {}, env_id=ENV, config=conf, torch_threads=0)


def test_a_scenario_file_of_another_env_is_refused_before_training(files, tmp_path, capsys):
    args = _args(files, tmp_path / "sw")
    args[args.index(str(files / "scen.yaml"))] = "configs/eval/ci.yaml"  # AUHRecovery-v6 scenarios
    assert main(args) == 2
    assert "evaluates 'auh_gym/AUHRecovery-v6'" in capsys.readouterr().err
    assert not (tmp_path / "sw" / "trials").exists()
