"""Policies by name for the command line: ``pid``, ``lqr``, ``mpc``, ``oracle``, ``random`` or a trained policy's path.

``oracle`` is privileged: the MPC on the env's true state (the evaluation gives it the whole observation and marks
its results ``privileged``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from agents.baselines import N_WRENCH, EnvFacts, LQRPolicy, PIDPolicy, RandomPolicy
from agents.mpc import MPCPolicy
from agents.train import ALGOS, algo_class

BASELINES = ("pid", "lqr", "mpc", "oracle", "random")
PRIVILEGED = ("oracle",)
"""The baselines that read the true state (the privileged block of the observation)."""


def policy_factory(spec: str) -> tuple[str, Callable[[Any], Any]]:
    """(name, make) where ``make(env)`` builds the policy for that (vector) env.

    ``make`` is a :class:`PolicyMaker`: picklable, so that Ray workers can build the same policy (a trained
    one travels with its files).
    """
    if spec in BASELINES:
        return spec, PolicyMaker(spec)
    path = Path(spec)
    if not path.exists():
        raise FileNotFoundError(f"policy {spec!r} is neither one of {list(BASELINES)} nor an existing file or folder")
    policy = TrainedPolicy(path)
    label = path.parent.name if path.suffix == ".zip" else path.name
    return f"{policy.algo}:{label}", PolicyMaker(spec, policy)


_LOADED: dict[str, TrainedPolicy] = {}
"""Trained policies unpacked in this (worker) process, by the hash of their files."""


class PolicyMaker:
    """``make(env)`` for a baseline name or a trained policy; pickled, a trained policy carries its files.

    The files (model, VecNormalize statistics, run config) are read when the maker is pickled, and unpacked
    into a temporary folder — once per process — where it is unpickled, so workers need no shared disk.
    """

    def __init__(self, spec: str, policy: TrainedPolicy | None = None) -> None:
        if spec not in BASELINES and policy is None:
            policy = TrainedPolicy(spec)
        self.spec = spec
        self.policy = policy
        self.files: dict[str, bytes] | None = None
        self.model_rel: str | None = None
        self.algo = policy.algo if policy is not None else None
        self.privileged = spec in PRIVILEGED

    def __call__(self, env: Any) -> Any:
        """The policy for ``env``."""
        if self.spec == "pid":
            return PIDPolicy(EnvFacts.of(env))
        if self.spec == "random":
            return RandomPolicy(seed=0, n_act=N_WRENCH if EnvFacts.of(env).action_mode == "wrench" else 9)
        if self.spec == "lqr":
            return LQRPolicy(EnvFacts.of(env))
        if self.spec in ("mpc", "oracle"):
            return MPCPolicy(EnvFacts.of(env), privileged=self.spec == "oracle")
        return self._trained().bind(env)

    def _trained(self) -> TrainedPolicy:
        if self.policy is not None:
            return self.policy
        import hashlib
        import tempfile

        if self.files is None or self.model_rel is None:
            raise RuntimeError(f"policy maker of {self.spec!r} has neither a loaded policy nor its files")
        h = hashlib.sha256()
        for rel in sorted(self.files):
            h.update(rel.encode() + b"\0" + self.files[rel])
        key = h.hexdigest()
        if key not in _LOADED:
            root = Path(tempfile.mkdtemp(prefix="auh-policy-"))
            for rel, data in self.files.items():
                (root / rel).parent.mkdir(parents=True, exist_ok=True)
                (root / rel).write_bytes(data)
            _LOADED[key] = TrainedPolicy(root / self.model_rel, algo=self.algo)
        self.policy = _LOADED[key]
        return self.policy

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        if self.policy is not None:
            state["files"], state["model_rel"] = _policy_files(self.policy.path)
        state["policy"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)


def _policy_files(model: Path) -> tuple[dict[str, bytes], str]:
    """The files a :class:`TrainedPolicy` of ``model`` reads, relative to the model's grandparent folder."""
    root = model.parent.parent
    cands = [model] + [d / n for d in (model.parent, model.parent.parent) for n in ("vecnormalize.pkl", "config.yml")]
    files = {str(c.relative_to(root)): c.read_bytes() for c in cands if c.is_file()}
    return files, str(model.relative_to(root))


class TrainedPolicy:
    """A trained SB3 model (``model.zip`` or a run folder), with its VecNormalize statistics if it has them.

    Loading unpickles Python objects from the files: load only files you trust.
    """

    def __init__(self, path: str | Path, algo: str | None = None) -> None:
        import pickle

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
