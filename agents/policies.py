"""Policies by name for the command line: ``pid``, ``lqr``, ``random`` or the path of a trained policy."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

BASELINES = ("pid", "lqr", "random")


def policy_factory(spec: str) -> tuple[str, Callable[[Any], Any]]:
    """(name, make) where ``make(env)`` builds the policy for that (vector) env."""
    from agents.baselines import EnvFacts, LQRPolicy, PIDPolicy, RandomPolicy

    if spec == "pid":
        return "pid", lambda env: PIDPolicy(EnvFacts.of(env))
    if spec == "random":
        return "random", lambda env: RandomPolicy(seed=0, n_act=5 if EnvFacts.of(env).action_mode == "wrench" else 9)
    if spec == "lqr":
        return "lqr", lambda env: LQRPolicy(EnvFacts.of(env))
    path = Path(spec)
    if not path.exists():
        raise FileNotFoundError(f"policy {spec!r} is neither one of {list(BASELINES)} nor an existing file or folder")
    policy = TrainedPolicy(path)
    label = path.parent.name if path.suffix == ".zip" else path.name
    return f"{policy.algo}:{label}", lambda env: policy.bind(env)


class TrainedPolicy:
    """A trained SB3 model (``model.zip`` or a run folder), with its VecNormalize statistics if it has them.

    Loading unpickles Python objects from the files: load only files you trust.
    """

    def __init__(self, path: str | Path, algo: str | None = None) -> None:
        import pickle

        from agents.train import ALGOS, algo_class

        p = Path(path)
        if p.is_dir():
            p = p / "best" / "best_model.zip" if (p / "best" / "best_model.zip").is_file() else p / "model.zip"
        if not p.is_file():
            raise FileNotFoundError(f"no model at {path} (a model .zip or a run folder with model.zip)")
        cfg = _run_config(p)
        name = algo or (cfg or {}).get("algo")
        tried = [name] if name else list(ALGOS)
        self.model: Any = None
        errors = []
        for a in tried:
            try:
                self.model = algo_class(a).load(str(p), device="cpu")
                self.algo = a
                break
            except Exception as exc:  # noqa: BLE001 - report every attempt below
                errors.append(f"{a}: {type(exc).__name__}: {exc}")
        if self.model is None:
            raise ValueError(f"{p} is not a loadable SB3 model ({'; '.join(errors)})")
        self.path = p
        self.norm = None
        for stats in (p.with_name("vecnormalize.pkl"), p.parent.parent / "vecnormalize.pkl"):
            if stats.is_file():
                with open(stats, "rb") as fh:
                    self.norm = pickle.load(fh)
                break
        self.n_obs = int(self.model.observation_space.shape[0])
        self.residual_spec = ((cfg or {}).get("hyperparams") or {}).get("residual")
        self.residual: Any = None

    def bind(self, env: Any) -> TrainedPolicy:
        """Attach to the env it will drive (a residual policy builds its base controller for it)."""
        if self.residual_spec:
            from agents.sb3_vec import make_residual

            self.residual = make_residual(self.residual_spec, env)
        return self

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
                ) -> tuple[Any, Any]:
        """SB3's predict on the normalised observation."""
        import numpy as np

        obs = np.asarray(observation, dtype=np.float32)
        if obs.shape[-1] != self.n_obs:
            raise ValueError(f"{self.path} expects {self.n_obs} observations, got {obs.shape[-1]}: the model was "
                             "trained on another environment configuration")
        raw = obs
        if self.norm is not None:
            obs = self.norm.normalize_obs(obs)
        act, state = self.model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        if self.residual_spec:
            if self.residual is None:
                raise ValueError(f"{self.path} is a residual policy: bind(env) it before predict")
            single = raw.ndim == 1
            start = np.zeros(len(raw) if not single else 1, dtype=bool) if episode_start is None else \
                np.asarray(episode_start, dtype=bool).reshape(-1)
            act = self.residual.combine(raw[None] if single else raw, np.atleast_2d(act), start)
            act = (act[0] if single else act).astype(np.float32)
        return act, state


def _run_config(model: Path) -> dict[str, Any] | None:
    import yaml

    for c in (model.parent / "config.yml", model.parent.parent / "config.yml"):
        if c.is_file():
            return yaml.safe_load(c.read_text())
    return None
