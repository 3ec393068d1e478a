"""Stable-Baselines3's VecEnv over the native batched vector env of :mod:`auh_gym` (one kernel for all envs).

SB3 resets a finished sub-env within the same step and hands back the last observation of the episode in
``info["terminal_observation"]`` (with ``info["TimeLimit.truncated"]`` when it was cut by the time limit);
the Gymnasium vector env resets on the next step. This adapter resets the finished sub-envs at once
(``reset_mask``), so SB3 sees its own convention, and passes ``is_success`` for SB3's success logging.

With ``residual={"base": "lqr" | "pid", "scale": s}`` the learner's actions are corrections: the env
receives clip(base(obs) + s · action), the base controller running on the same observations (residual
policy learning: the learner starts from the baseline's behaviour).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

import auh_gym  # noqa: F401
from agents.baselines import EnvFacts, LQRPolicy, PIDPolicy
from auh_gym.core import N_BASE_OBS


class AUHSB3VecEnv(VecEnv):
    """``n_envs`` AUH envs (``gymnasium.make_vec(env_id, ...)``) as one SB3 VecEnv."""

    def __init__(self, env_id: str, n_envs: int, env_kwargs: dict[str, Any] | None = None,
                 residual: dict[str, Any] | None = None) -> None:
        import gymnasium as gym

        self.env_id = env_id
        self.vec = gym.make_vec(env_id, num_envs=n_envs, **(env_kwargs or {}))
        super().__init__(n_envs, self.vec.single_observation_space, self.vec.single_action_space)
        self._actions: np.ndarray | None = None
        self._seed_next: int | None = None
        self.residual = make_residual(residual, self.vec) if residual else None
        self._obs: np.ndarray | None = None
        self._start = np.ones(n_envs, dtype=bool)
        self.render_mode = None

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seeds sub-env i with seed + i at the next reset (SB3's convention)."""
        self._seed_next = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def reset(self) -> np.ndarray:
        """Reset every sub-env (seeded if :meth:`seed` was called)."""
        seed = self._seed_next
        self._seed_next = None
        obs, _ = self.vec.reset(seed=seed)
        self._obs, self._start[:] = obs, True
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        """Hold the actions for :meth:`step_wait`."""
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        if self.residual is not None:
            assert self._obs is not None, "reset first"
            a = self.residual.combine(self._obs, a, self._start)
            self._start[:] = False
        self._actions = a

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """Step all sub-envs; finished ones are reset at once (SB3's convention)."""
        assert self._actions is not None, "step_async first"
        obs, rew, term, trunc, info = self.vec.step(self._actions)
        done = term | trunc
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if done.any():
            idx = np.nonzero(done)[0]
            for i in idx:
                infos[i] = {"terminal_observation": obs[i].copy(),
                            "TimeLimit.truncated": bool(trunc[i] and not term[i]),
                            "is_success": bool(info["is_success"][i]), "outcome": str(info["outcome"][i])}
            fresh, _ = self.vec.reset(options={"reset_mask": done})
            obs = obs.copy()
            obs[idx] = fresh[idx]
            self._start[idx] = True
        self._obs = obs
        return obs, rew.astype(np.float32), done, infos

    def close(self) -> None:
        """Close the vector env."""
        self.vec.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """An attribute of the adapter, once per index (the sub-envs share one engine)."""
        return [getattr(self, attr_name, None) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set an attribute of the adapter."""
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        """Not supported: the sub-envs are one batched engine."""
        raise AttributeError(f"AUHSB3VecEnv has no per-env method {method_name!r}")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        """No sub-env is wrapped."""
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        """No images (render the Gymnasium env instead)."""
        return [None] * self.num_envs

    def _get_indices(self, indices: VecEnvIndices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices


class Residual:
    """A base controller plus scaled corrections: the action the env gets in residual learning."""

    def __init__(self, base: Any, scale: float) -> None:
        if not 0.0 < scale <= 2.0:
            raise ValueError(f"residual.scale = {scale}; allowed: (0, 2]")
        self.base, self.scale = base, float(scale)

    def combine(self, obs: np.ndarray, correction: np.ndarray, episode_start: np.ndarray) -> np.ndarray:
        """clip(base(obs) + scale · correction, −1, 1), batched."""
        n_pol = N_BASE_OBS + correction.shape[1]
        base, _ = self.base.predict(np.asarray(obs)[:, :n_pol], episode_start=episode_start)
        return np.clip(np.asarray(base, dtype=np.float64) + self.scale * correction, -1.0, 1.0)


def make_residual(spec: dict[str, Any], env: Any) -> Residual:
    """A :class:`Residual` from ``{"base": "lqr" | "pid", "scale": s}`` for the (vector) env ``env``."""
    if not isinstance(spec, dict) or set(spec) - {"base", "scale"}:
        raise ValueError(f"residual = {spec!r}; allowed: a mapping with 'base' (lqr, pid) and 'scale'")
    bases = {"lqr": LQRPolicy, "pid": PIDPolicy}
    name = spec.get("base", "lqr")
    if name not in bases:
        raise ValueError(f"residual.base = {name!r}; allowed: {sorted(bases)}")
    return Residual(bases[name](EnvFacts.of(env)), float(spec.get("scale", 0.3)))
