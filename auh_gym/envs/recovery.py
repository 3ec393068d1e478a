"""The recovery environments: bring the AUH from tens of metres out to the station beside the ship and hold it.

## Description
A dish-shaped autonomous underwater hovering vehicle (AUH: 1.0 m × 0.44 m, 122.6 kg) beside a 20 m host ship
that keeps its position in a seeded Pierson–Moskowitz sea. The vehicle feels the waves as the ship changes
them (scattered and radiated waves, from a Capytaine multibody database), moves on a 6-DOF nonlinear Cummins
model (:mod:`hydro.sim`) and must reach the recovery station (default (3, −2.4, −2) m in the ship frame,
below the ship's bilge) and hold it with little motion relative to the ship, which itself heaves, rolls and
pitches. It knows only what its sensors tell it (:mod:`auh_gym.sensors`).

Ids: ``auh_gym/AUHRecovery-v6`` (start 12–22 m out, waves Hs 0.25–1 m from six headings),
``auh_gym/AUHStationKeep-v6`` (start within 2 m of the station, hold for 120 s), ``auh_gym/AUHRecoveryCalm-v6``
(no waves, no current).

## Action Space
``Box(-1, 1, (7,), float32)`` with ``action_mode: wrench`` (default); values outside [−1, 1] are clipped:

| Num | Action | Frame | Unit at 1 (that axis alone drives the most loaded thruster to its 122.6 N) |
|-----|--------|-------|-----------|
| 0 | surge force X | AUH body (x forward) | 347 N |
| 1 | sway force Y | AUH body (y to port) | 347 N |
| 2 | heave force Z (thrust vectored up) | AUH body (z up) | 490 N |
| 3 | roll moment K (thrust vectored up on one side, down on the other) | AUH body | 156 N·m |
| 4 | pitch moment M | AUH body | 156 N·m |
| 5 | yaw moment N | AUH body | 221 N·m |
| 6 | buoyancy-engine rate (both engines) | — | +10 ml/s each (lighter: rises) |

Each vectoring rim thruster gives a horizontal (tangential) and a vertical component, 8 virtual actuators that
span the 6-DOF wrench; :mod:`auh_gym.allocation` splits the wrench among them by least norm and, where a
thruster would pass its limit, scales the whole wrench down together (its direction kept). With ``action_mode:
thrusters``: ``Box(-1, 1, (9,))``: the four thrusts (× 122.6 N), the four vectoring angles (× 90°) and the
buoyancy-engine rate. Thrust and angle follow their commands with first-order lags (0.2 s, 0.3 s); the engines
are rate-limited and saturate at ±500 ml.

## Observation Space
``Box(float32)`` of {n_base} + n_actions (+ {n_priv} privileged) values, each clipped to the bounds shown
(the table is :mod:`auh_gym.observation`'s, which the kernel writes and the navigation filter reads):

{observation_table}

Sensor rates, noise, latency and dropouts come from the named presets of ``configs/env/sensors.yaml``
(``ideal``, ``typical``, ``flume``, ``degraded``); the privileged block is off unless ``privileged: true``.

## Rewards
The named terms of :mod:`auh_gym.rewards` (progress, distance, station_motion, energy, safety, success,
failure), weighted in the config's ``reward`` block; each weighted term is in ``info`` as ``reward_<name>``.

## Starting State
At rest, upright, at a random yaw; at a random range, bearing and depth from the station (the config's
``start``). Per reset the env draws from its own seeded generator: Hs, Tp and heading of the sea (random
phases), the current, the sensors' noise multiplier and the vehicle's mass, inertia and damping.
``reset(options=...)`` fixes any of :data:`auh_gym.core.OPTION_KEYS`; the draws are in ``info["scenario"]``.

## Episode End
Terminated: success (held within 0.5 m of the moving station, 0.25 m/s speed relative to it and 5°/s angular
rate relative to the ship's, for 10 s, if
``success.terminate``), collision with the hull, breaching the surface (the AUH's top above the local
incident wave), leaving the operating area, or a non-finite state: ``info["outcome"]`` says which and
``info["is_success"]`` whether the hold succeeded. Truncated at ``time_limit_s`` (300 s; station keeping 120 s).

## Arguments
``gymnasium.make(id, config=<yaml path or EnvConfig>, overrides=<dict merged into the YAML>,
render_mode="rgb_array" | "human")``; ``gymnasium.make_vec(id, num_envs=N)`` builds
:class:`AUHRecoveryVectorEnv` (one batched numba kernel for all N; same seeds → same trajectories as
N single envs seeded ``seed, seed + 1, …``).

## Version History
- v0: first release.
- v1: the hydrodynamic database's version 2 (schema 4): the ship's lid along its hull (v0's lay across it),
  and the ship's near-hull flow tabulated on a fine grid; the AUH's wave loads and its coupling to the ship's
  motion beside the hull changed (its roll under the bilge most). Spaces, rewards and episode ends as in v0.
- v2: the database's schema 5: the ship's part of the AUH's wave loads calibrated on the multibody's AUH mesh,
  interpolated cubically over frequency and position, on a far grid twice as fine and a multibody grid denser
  across the bilge (against direct solves the RAOs' errors fell from up to 100 % to up to 17 %, docs/database.md).
  Spaces, rewards and episode ends as in v1.
- v3 (issue 15): the vehicle's dynamics rebuilt as the two-layer seakeeping–manoeuvring model of :mod:`hydro.sim`
  (a body-axes manoeuvring layer with the added-mass Coriolis and Munk terms; a linear seakeeping layer whose loads
  follow the seakeeping reference, the slow position without its wave-frequency part, exact at constant velocity,
  rather than a 30 s low-pass of the CG, and whose free DOFs hand their low-frequency motion to the manoeuvring
  layer; the memory refitted with K̂(0) = 0; drag relative to the water's slow motion, the Stokes drift
  included; the ship's share of the database's mean drift loads in the manoeuvring layer; 0.05 s physics steps,
  two per env step). A free AUH no longer spins or sinks; every episode starts on the steady-state wave response of its
  start, so ``wave_ramp_s`` must be 0; the coefficient table takes every other far-grid node. The disc meets its
  Munk pitch instability near 0.42 m/s under control, so the baselines approach at 0.3 m/s. Spaces, rewards and
  episode ends as in v2; the observation is of the total (slow ⊕ wave-frequency) motion.
- v4 (issue 15): the wave loads follow the vehicle smoothly. The table look-up returns each load's gradient too,
  and between look-ups (every 10 cm of the seakeeping reference, or on leaving its table cell) the loads are
  carried along it in 2 mm steps, where v3 held them for 1 cm and then jumped; A∞ and the memory are looked up
  every 50 cm (v3: 5 cm). The same accuracy at the 95th percentile, ten times better at the median, jumps a fifth
  of v3's, and a tenth of the look-ups. Spaces, rewards and episode ends as in v3.
- v5 (issue 16): the roll and pitch damping the flume calibrated. The simulation config's ratio of critical is
  0.1023 (was an assumed 0.1) and its quadratic roll and pitch drag none (was an assumed 10.3 N·m·s²/rad²), as
  ``auh calibrate`` on the reference study's Table 4 writes them; each episode draws the ratio within the
  calibration's 95 % interval [0.084, 0.277] (triangular, mode 0.1023; v4: ±20 % with the other damping), reported
  as ``roll_pitch_damping_ratio`` in the scenario and accepted as a reset option. Spaces, rewards and episode ends
  as in v4.
- v6 (issue 18): full attitude authority and what the vehicle may know of the ship. The ``wrench`` action has 7
  values (X, Y, Z, K, M, N, buoyancy rate; v5: 5, without roll and pitch moments), allocated to the thrusters'
  8 horizontal and vertical components. The success rule and the reward's motion term take the angular rate
  relative to the ship's, |ω − ω_ship| (v5: the absolute rate, which an AUH held rigidly on the rolling ship
  would fail). The observation gains the ship's motion-reference data over an acoustic or optical link (14
  values: the ship's roll, pitch, rates, the station's heave, velocity, acceleration, the sample's age and link)
  and the DVL's mode (3): the DVL reports velocity relative to what it locks on (bottom, hull or water track; v5:
  over ground, which a DVL in deep water cannot). The privileged block gains the ship's true roll, pitch and
  rates and the station's true acceleration (8). The default sea adds the oblique headings 45° and 135°. The
  noise draws per step grew (32; v5: 18), so the same seed gives other noise.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from auh_gym import core, observation, rewards
from auh_gym.config import EnvConfig, load_env_config
from auh_gym.render import Renderer

__doc__ = (__doc__ or "").format(observation_table=observation.table(), n_base=observation.N_BASE_OBS,
                                 n_priv=observation.N_PRIV_OBS)

DEFAULT_CONFIG = "configs/env/recovery.yaml"


def _config(config: str | EnvConfig, overrides: Mapping[str, Any] | None) -> EnvConfig:
    if isinstance(config, EnvConfig):
        if overrides:
            raise ValueError("overrides apply to a YAML config; pass a modified EnvConfig instead")
        return config
    return load_env_config(config, overrides)


def _spaces(engine: core.Engine) -> tuple[spaces.Box, spaces.Box]:
    lo, hi = core.obs_bounds(engine.n_act, engine.cfg.privileged)
    obs = spaces.Box(lo.astype(np.float32), hi.astype(np.float32), dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, (engine.n_act,), dtype=np.float32)
    return obs, act


def check_actions(actions: Any, shape: tuple[int, ...]) -> np.ndarray:
    """Actions as a float64 array of ``shape`` (finiteness is checked by the kernel), or ``ValueError``."""
    if type(actions) is not np.ndarray or actions.dtype != np.float64:
        try:
            actions = np.asarray(actions, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"action must be numbers of shape {shape}, got {actions!r}") from exc
    if actions.shape != shape:
        raise ValueError(f"action has shape {actions.shape}; expected {shape}")
    return actions


def _scenario_dict(sc: core.Scenario) -> dict[str, Any]:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in sc._asdict().items()}


class AUHRecoveryEnv(gym.Env):
    """One AUH recovery episode at a time (see the module docstring for spaces, reward and ends)."""

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(self, config: str | EnvConfig = DEFAULT_CONFIG, overrides: Mapping[str, Any] | None = None,
                 render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}; allowed: {self.metadata['render_modes']} or None")
        self.cfg = _config(config, overrides)
        self.engine = core.Engine(self.cfg, 1)
        self.observation_space, self.action_space = _spaces(self.engine)
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.cfg.ctrl_dt_s))}
        self.render_mode = render_mode
        self._mask = np.ones(1, dtype=bool)
        self._keys = [f"reward_{n}" for n in rewards.TERMS]
        self._max_steps = self.cfg.max_steps
        self._done: str | None = None
        self._renderer: Any = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; ``options`` may fix any of :data:`auh_gym.core.OPTION_KEYS`."""
        super().reset(seed=seed)
        self._rngs = [self.np_random]
        sc = self.engine.reset_one(0, self.np_random, options)
        self._done = None
        if self._renderer is not None:
            self._renderer.clear()
        info = {"scenario": _scenario_dict(sc), "distance_m": float(self.engine.arrays.track[0, 0])}
        if self.render_mode == "human":
            self.render()
        return self.engine.arrays.obs32[0].copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One control step (``ctrl_dt_s``) with ``action`` held."""
        if self._done is not None:
            raise RuntimeError(f"the episode has ended ({self._done}); call reset() before step()")
        a = check_actions(action, (self.engine.n_act,))
        eng = self.engine
        e = eng.arrays
        eng.step(a.reshape(1, -1), self._mask, self._rngs)
        code = int(eng.codes[0])
        terminated = code != core.RUNNING
        track = e.track[0].tolist()
        truncated = not terminated and track[3] >= self._max_steps
        info: dict[str, Any] = dict(zip(self._keys, (eng.terms[0] * eng.weights).tolist(), strict=True))
        info["distance_m"] = track[0]
        info["is_success"] = track[2] > 0.5
        info["outcome"] = core.OUTCOMES[code] if terminated else ("time_limit" if truncated else "running")
        if terminated or truncated:
            self._done = info["outcome"]
        if self.render_mode == "human":
            self.render()
        return e.obs32[0].copy(), float(e.reward[0]), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """The top and side views as an RGB array (``rgb_array``), or drawn in a window (``human``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None

        if self._renderer is None:
            self._renderer = Renderer(self.engine, human=self.render_mode == "human")
        frame = self._renderer.frame(0)
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        """Close the render window, if any."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class AUHRecoveryVectorEnv(VectorEnv):
    """``num_envs`` recovery episodes stepped together by one batched kernel (autoreset on the next step).

    Sub-env i draws from its own generator, seeded ``seed + i`` by ``reset(seed=seed)`` (or from a list of
    seeds), exactly as ``AUHRecoveryEnv().reset(seed=seed + i)`` would: the same trajectories.
    ``reset(options={"reset_mask": mask, ...})`` resets only the masked sub-envs; other options apply to
    every sub-env reset. ``render()`` draws sub-env 0.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, config: str | EnvConfig = DEFAULT_CONFIG,
                 overrides: Mapping[str, Any] | None = None, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}; allowed: {self.metadata['render_modes']} or None")
        self.cfg = _config(config, overrides)
        self.engine = core.Engine(self.cfg, num_envs)
        self.num_envs = self.engine.n
        self.single_observation_space, self.single_action_space = _spaces(self.engine)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._renderer: Any = None

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the sub-envs (all, or ``options["reset_mask"]``); an int seed seeds sub-env i with seed + i."""
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"reset got {len(seeds)} seeds for {n} sub-envs")
        opts = dict(options or {})
        mask = np.asarray(opts.pop("reset_mask", np.ones(n, dtype=bool)), dtype=bool)
        if mask.shape != (n,):
            raise ValueError(f"options['reset_mask'] has shape {mask.shape}; expected ({n},)")
        if seed is not None:  # else every sub-env goes on with its own generator
            for i in np.nonzero(mask)[0]:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        scen = [self.engine.reset_one(int(i), self._rngs[i], opts) for i in np.nonzero(mask)[0]]
        self._autoreset[mask] = False
        info: dict[str, Any] = {"distance_m": self.engine.arrays.track[:, 0].copy(),
                                "scenario": [_scenario_dict(s) for s in scen]}
        return self.engine.arrays.obs32.copy(), info

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One control step of every sub-env; those that ended at the last step are reset instead."""
        a = check_actions(actions, (self.num_envs, self.engine.n_act))
        eng = self.engine
        again = self._autoreset.copy()
        for i in np.nonzero(again)[0]:
            eng.reset_one(int(i), self._rngs[i])
        stepping = ~again
        eng.step(a, stepping, self._rngs)
        codes = np.where(stepping, eng.codes, core.RUNNING)
        terms = eng.terms * eng.weights[None]
        terms[again] = 0.0
        reward = np.where(again, 0.0, eng.arrays.reward)
        terminated = codes != core.RUNNING
        truncated = stepping & ~terminated & eng.truncated()
        self._autoreset = terminated | truncated
        info: dict[str, Any] = {f"reward_{n}": terms[:, k] for k, n in enumerate(rewards.TERMS)}
        info["distance_m"] = eng.arrays.track[:, 0].copy()
        info["is_success"] = eng.arrays.track[:, 2] > 0.5
        outcome = np.array(core.OUTCOMES, dtype=object)[codes]
        outcome[truncated] = "time_limit"
        info["outcome"] = outcome
        return eng.arrays.obs32.copy(), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The top and side views as an RGB array (``rgb_array``), or drawn in a window (``human``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None

        if self._renderer is None:
            self._renderer = Renderer(self.engine, human=False)
        return self._renderer.frame(0)

    def close_extras(self, **kwargs: Any) -> None:
        """Close the renderer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
