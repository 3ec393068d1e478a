"""Training with Stable-Baselines3 from RL-Zoo-style configs, into a self-describing run folder.

A config file (``configs/agents/<algo>.yml``) maps env ids to hyperparameters: ``policy``, ``n_envs``,
``n_timesteps``, ``normalize`` (VecNormalize of observations and rewards), ``policy_kwargs``, ``env_kwargs``,
``residual`` (``{base: lqr|pid, scale: s}``: learn corrections to a baseline, see :mod:`agents.sb3_vec`)
(passed to ``gymnasium.make_vec``: ``config``, ``overrides``), RL Zoo's ``noise_type``/``noise_std`` for
TD3, and every other key to the algorithm's constructor. The same file works with
``python -m rl_zoo3.train -conf``.

A run folder holds: ``config.yml`` (the resolved hyperparameters and the run's arguments),
``command.txt``, ``versions.json`` (packages and git revision), ``checkpoints/`` (model and VecNormalize
statistics every ``checkpoint_every`` steps), ``best/best_model.zip`` (best periodic evaluation),
``eval/evaluations.npz``, ``monitor.csv``, ``tb/`` (TensorBoard), ``model.zip`` and ``vecnormalize.pkl``
(the final ones) and ``training_curve.png``. ``resume`` continues a run from its latest model.

Loading a model or a VecNormalize file unpickles Python objects: load only files you trust.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import platform
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.evaluate import git_revision
from auh_gym.config import resolve
from hydro.atomic import atomic_path, atomic_text

ALGOS = ("ppo", "sac", "td3")
RUN_KEYS = ("policy", "n_envs", "n_timesteps", "normalize", "policy_kwargs", "env_kwargs", "noise_type", "noise_std",
            "residual")
"""Config keys the trainer reads itself; all others go to the algorithm."""
EVAL_ENVS_MAX = 16
"""The periodic evaluation runs at most this many episodes side by side (the rest one after another)."""


def algo_class(algo: str) -> Any:
    """The SB3 class of ``algo``."""
    import stable_baselines3 as sb3

    if algo not in ALGOS:
        raise ValueError(f"algo = {algo!r}; allowed: {list(ALGOS)}")
    return {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[algo]


def allowed_keys(algo: str) -> set[str]:
    """The hyperparameter keys of ``algo``: the trainer's own and its SB3 constructor's."""
    cls = algo_class(algo)
    return set(RUN_KEYS) | (set(inspect.signature(cls.__init__).parameters) - {"self", "env", "policy"})


def apply_overrides(algo: str, hp: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """``hp`` with ``overrides`` applied (a copy); a dotted key sets a nested one (``policy_kwargs.net_arch``).

    An unknown top-level key → ``ValueError`` naming it and the allowed ones.
    """
    import copy

    out = copy.deepcopy(hp)
    allowed = allowed_keys(algo)
    for key, value in overrides.items():
        parts = str(key).split(".")
        if parts[0] not in allowed:
            raise ValueError(f"hyperparameter {key!r}: unknown key {parts[0]!r} for {algo}; allowed: {sorted(allowed)}")
        d = out
        for k in parts[:-1]:
            d.setdefault(k, {})
            if not isinstance(d[k], dict):
                raise ValueError(f"hyperparameter {key!r}: {k!r} is {d[k]!r}, not a mapping")
            d = d[k]
        d[parts[-1]] = copy.deepcopy(value)
    out["n_timesteps"] = int(float(out.get("n_timesteps", 1e5)))
    return out


def load_hyperparams(algo: str, env_id: str, path: str | Path | None = None) -> dict[str, Any]:
    """The hyperparameters of ``env_id`` in ``path`` (default ``configs/agents/<algo>.yml``), checked."""
    p = resolve(path or f"configs/agents/{algo}.yml")
    if not p.is_file():
        raise FileNotFoundError(f"hyperparameter file {p} not found")
    data = yaml.safe_load(p.read_text()) or {}
    if env_id not in data:
        raise ValueError(f"{p} has no hyperparameters for env id {env_id!r}; it has {sorted(data)}")
    hp = dict(data[env_id])
    allowed = allowed_keys(algo)
    unknown = sorted(set(hp) - allowed)
    if unknown:
        raise ValueError(f"{p}, {env_id}: unknown key(s) {unknown} for {algo}; allowed: {sorted(allowed)}")
    if isinstance(hp.get("policy_kwargs"), str):
        raise ValueError(f"{p}, {env_id}: write policy_kwargs as a YAML mapping, not a string")
    hp.setdefault("policy", "MlpPolicy")
    hp.setdefault("n_envs", 1)
    hp["n_timesteps"] = int(float(hp.get("n_timesteps", 1e5)))
    return hp


@dataclasses.dataclass
class TrainArgs:
    """The arguments of one training run (those of `auh train`)."""

    algo: str
    env_id: str = "auh_gym/AUHRecovery-v6"
    config: str | None = None
    timesteps: int | None = None
    seed: int = 0
    n_envs: int | None = None
    out: str | None = None
    resume: str | None = None
    eval_every: int = 50_000
    eval_episodes: int = 16
    checkpoint_every: int = 200_000
    progress: bool = True
    hyperparams: dict[str, Any] | None = None  # overrides of the config's (dotted keys for nested ones)
    torch_threads: int | None = None  # None: torch's default


def _versions() -> dict[str, Any]:
    import gymnasium
    import numba
    import stable_baselines3
    import torch

    return {"python": platform.python_version(), "numpy": np.__version__, "torch": torch.__version__,
            "stable_baselines3": stable_baselines3.__version__, "gymnasium": gymnasium.__version__,
            "numba": numba.__version__, "git_revision": git_revision(), "platform": platform.platform()}


def make_vec_env(env_id: str, n_envs: int, env_kwargs: dict[str, Any], normalize: bool, monitor: str | None = None,
                 training: bool = True, residual: dict[str, Any] | None = None) -> Any:
    """The SB3 VecEnv of a run: native batched envs, episode monitor, optional VecNormalize."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from agents.sb3_vec import AUHSB3VecEnv

    env: Any = VecMonitor(AUHSB3VecEnv(env_id, n_envs, env_kwargs, residual=residual), filename=monitor,
                          info_keywords=("is_success",))
    if normalize:
        env = VecNormalize(env, norm_obs=True, norm_reward=training, training=training)
    return env


def train(args: TrainArgs) -> Path:
    """Train (or resume) a run; returns its folder."""
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.noise import NormalActionNoise
    from stable_baselines3.common.vec_env import VecNormalize

    cls = algo_class(args.algo)
    if args.torch_threads is not None:
        import torch

        torch.set_num_threads(args.torch_threads)
    if args.resume:
        run = Path(args.resume)
        cfg_path = run / "config.yml"
        if not cfg_path.is_file():
            raise FileNotFoundError(f"--resume {run}: no config.yml there (not a run folder of `auh train`)")
        saved = yaml.safe_load(cfg_path.read_text())
        if saved["algo"] != args.algo:
            raise ValueError(f"--resume {run} is a {saved['algo']} run, not {args.algo}")
        hp, env_id, seed = saved["hyperparams"], saved["env_id"], int(saved["seed"])
    else:
        env_id, seed = args.env_id, args.seed
        hp = load_hyperparams(args.algo, env_id, args.config)
        if args.hyperparams:
            hp = apply_overrides(args.algo, hp, args.hyperparams)
        if args.n_envs is not None:
            if args.n_envs < 1:
                raise ValueError(f"n_envs = {args.n_envs}; allowed: ≥ 1")
            hp["n_envs"] = args.n_envs
        if args.timesteps is not None:
            if args.timesteps < 1:
                raise ValueError(f"timesteps = {args.timesteps}; allowed: ≥ 1")
            hp["n_timesteps"] = args.timesteps
        stamp = time.strftime("%Y%m%d-%H%M%S")
        run = Path(args.out or f"runs/{args.algo}/{env_id.split('/')[-1]}_seed{seed}_{stamp}")
        run.mkdir(parents=True, exist_ok=True)
        conf_file = args.config or f"configs/agents/{args.algo}.yml"
        atomic_text(run / "config.yml", yaml.safe_dump({"algo": args.algo, "env_id": env_id, "seed": seed,
                                                          "config_file": conf_file, "hyperparams": hp},
                                                         sort_keys=False))
    with open(run / "command.txt", "a") as fh:
        fh.write(" ".join(shlex.quote(a) for a in sys.argv) + "\n")
    atomic_text(run / "versions.json", json.dumps(_versions(), indent=1))
    env_kwargs = dict(hp.get("env_kwargs") or {})
    n_envs, total = int(hp["n_envs"]), int(args.timesteps if (args.resume and args.timesteps) else hp["n_timesteps"])
    normalize = bool(hp.get("normalize", False))
    residual = hp.get("residual")
    env = make_vec_env(env_id, n_envs, env_kwargs, normalize, monitor=str(run / "monitor.csv"), residual=residual)
    eval_env = make_vec_env(env_id, min(args.eval_episodes, EVAL_ENVS_MAX), env_kwargs, normalize, training=False,
                            residual=residual)
    kwargs = {k: v for k, v in hp.items() if k not in RUN_KEYS}
    if hp.get("noise_type"):
        if hp["noise_type"] != "normal":
            raise ValueError(f"noise_type = {hp['noise_type']!r}; allowed: 'normal'")
        n_act = env.action_space.shape[0]
        kwargs["action_noise"] = NormalActionNoise(np.zeros(n_act), float(hp.get("noise_std", 0.1)) * np.ones(n_act))
    if args.resume:
        latest = _latest_model(run)
        if normalize:
            stats = run / "vecnormalize.pkl"
            if latest.parent.name == "checkpoints":  # model_<N>_steps.zip beside model_vecnormalize_<N>_steps.pkl
                stats = latest.with_name(latest.name.replace("model_", "model_vecnormalize_").replace(".zip", ".pkl"))
            env = VecNormalize.load(str(stats), env.venv)
            env.training = True
        model = cls.load(str(latest), env=env, device="cpu", tensorboard_log=str(run / "tb"))
        reset = False
    else:
        env.seed(seed)
        model = cls(hp["policy"], env, seed=seed, device="cpu", verbose=0, tensorboard_log=str(run / "tb"),
                    policy_kwargs=dict(hp.get("policy_kwargs") or {}), **kwargs)
        reset = True
    eval_env.seed(seed + 10_000)
    per = max(1, n_envs)
    callbacks = CallbackList([
        CheckpointCallback(save_freq=max(1, args.checkpoint_every // per), save_path=str(run / "checkpoints"),
                           name_prefix="model", save_vecnormalize=normalize),
        EvalCallback(eval_env, best_model_save_path=str(run / "best"), log_path=str(run / "eval"),
                     eval_freq=max(1, args.eval_every // per), n_eval_episodes=args.eval_episodes,
                     deterministic=True, verbose=0),
    ])
    model.learn(total_timesteps=total, callback=callbacks, progress_bar=args.progress, tb_log_name=args.algo,
                reset_num_timesteps=reset)
    with atomic_path(run / "model.zip") as tmp:
        model.save(str(tmp))
    if normalize:
        with atomic_path(run / "vecnormalize.pkl") as tmp:
            env.save(str(tmp))
    if normalize and (run / "best" / "best_model.zip").is_file():
        with atomic_path(run / "best" / "vecnormalize.pkl") as tmp:
            env.save(str(tmp))
    env.close()
    eval_env.close()
    plot_training_curve(run)
    return run


def _latest_model(run: Path) -> Path:
    ck = sorted((run / "checkpoints").glob("model_*_steps.zip"), key=lambda p: int(p.stem.split("_")[-2]))
    if (run / "model.zip").is_file() and (not ck or (run / "model.zip").stat().st_mtime >= ck[-1].stat().st_mtime):
        return run / "model.zip"
    if ck:
        return ck[-1]
    raise FileNotFoundError(f"{run}: no model.zip and no checkpoint to resume from")


def plot_training_curve(run: str | Path) -> Path | None:
    """``training_curve.png``: episode return (monitor) and evaluation return and success rate over steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = Path(run)
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    mon = run / "monitor.csv"
    if mon.is_file():
        import pandas as pd

        df = pd.read_csv(mon, skiprows=1)
        if len(df):
            steps = np.cumsum(df["l"].to_numpy())
            ax[0].plot(steps, df["r"].rolling(50, min_periods=1).mean(), lw=1, label="training episodes (mean of 50)")
            if "is_success" in df:
                ax[1].plot(steps, df["is_success"].astype(float).rolling(100, min_periods=1).mean(), lw=1,
                           label="training episodes (mean of 100)")
    ev = run / "eval" / "evaluations.npz"
    if ev.is_file():
        d = np.load(ev)
        ax[0].plot(d["timesteps"], d["results"].mean(axis=1), "o-", ms=3, label="evaluation (deterministic)")
        if "successes" in d and d["successes"].size:
            ax[1].plot(d["timesteps"], d["successes"].mean(axis=1), "o-", ms=3, label="evaluation")
    ax[0].set_ylabel("episode return")
    ax[1].set_ylabel("success rate")
    ax[1].set_xlabel("environment steps")
    for a in ax:
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8)
        else:
            a.text(0.5, 0.5, "no finished episode yet", transform=a.transAxes, ha="center", color="0.5")
    fig.suptitle(run.name)
    fig.tight_layout()
    out = run / "training_curve.png"
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return out
