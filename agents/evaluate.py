"""The evaluation harness: seeded rollouts of any policy over a fixed scenario set, and their metrics.

Every policy answers SB3's ``predict(obs, state, episode_start, deterministic)``. The harness runs each
scenario's episodes together in one native vector env (both cores), with the privileged block switched on
for its own bookkeeping: the policy sees only the sensor part of the observation (a policy with ``privileged =
True``, the oracle, sees it all, and its results say ``"privileged": true``), the metrics come from the true state.

Metrics per scenario (means over its episodes unless said):

=======================  ============================================================================
key                      meaning
=======================  ============================================================================
``success_rate``         fraction of episodes that held the station (the env's success: 0.5 m, 0.25 m/s,
                         5°/s relative to the ship's rate, for 10 s)
``success_ci``           its Wilson 95 % interval [low, high] (:func:`wilson_interval`); ``overall``'s is
                         that of all the set's episodes pooled
``time_to_station_s``    time of the first arrival within the position tolerance, over the episodes
                         that arrived (null if none did)
``rms_position_m``       RMS distance to the moving station from the first arrival to the episode's end
``rms_heave_m``          RMS vertical offset from the moving station over the same steps
``rms_roll_deg``,        RMS roll and pitch of the AUH relative to the ship's over the same steps
``rms_pitch_deg``
``energy_used``          ∫ Σ_i (T_i / T_max)² dt over the episode, s (the energy reward term's integral)
``collisions``           episodes that ended on the hull (count)
``breaches``             episodes that broke the surface (count)
``outcomes``             count per ending (success, hull_collision, surface_breach, left_area, …)
``spectra``              mean one-sided spectra of the relative roll and pitch at the station (where the motion
                         is): ``omega_rad_s`` and ``roll_deg2_s_rad``, ``pitch_deg2_s_rad`` over the
                         ``episodes`` that held the station long enough (:data:`SPECTRUM_SAMPLES`; else null)
=======================  ============================================================================
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.signal import welch

import auh_gym  # noqa: F401
from auh_gym.config import resolve
from auh_gym.core import N_BASE_OBS
from auh_runner.distributed import check_backend, map_unordered
from hydro.atomic import atomic_write

METRICS = ("success_rate", "time_to_station_s", "rms_position_m", "rms_heave_m", "rms_roll_deg", "rms_pitch_deg",
           "energy_used", "collisions", "breaches")
"""The per-scenario metric keys of a results file (a contract: scripts read them)."""
Z_95 = 1.959963984540054
"""The standard normal's two-sided 95 % quantile."""
SPECTRUM_SAMPLES = 256
"""Samples per Welch segment of the relative roll and pitch spectra (25.6 s at 0.1 s: Δω = 0.245 rad/s); an episode
with fewer samples at the station has none."""
SPECTRUM_MAX_RAD_S = 5.0
"""The spectra are kept up to this frequency (the waves' band; the rest is the controllers' own chatter)."""
SPECTRUM_DIGITS = 6
"""Decimals kept of the spectra in a results file (deg²·s/rad)."""
TRACK_EVERY = 10
"""Control steps between the recorded trajectory points of an episode (1 s at 0.1 s)."""


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One named scenario: reset options and env-config overrides."""

    name: str
    options: Mapping[str, Any]
    overrides: Mapping[str, Any]


@dataclasses.dataclass(frozen=True)
class ScenarioSet:
    """A scenario file: the env, episodes per scenario, the base seed and the scenarios."""

    env_id: str
    episodes: int
    seed: int
    scenarios: tuple[Scenario, ...]
    path: str


def load_scenarios(path: str | Path) -> ScenarioSet:
    """A scenario set from YAML; unknown keys or a malformed scenario → ``ValueError`` naming it."""
    p = resolve(path)
    if not p.is_file():
        raise FileNotFoundError(f"scenario file {p} not found")
    data = yaml.safe_load(p.read_text()) or {}
    allowed = {"env_id", "episodes", "seed", "scenarios"}
    if not isinstance(data, dict) or set(data) - allowed:
        raise ValueError(f"{p}: unknown key(s) {sorted(set(data) - allowed)}; allowed: {sorted(allowed)}")
    raw = data.get("scenarios")
    if not isinstance(raw, list) or not raw:
        raise ValueError(f"{p}: 'scenarios' must be a non-empty list")
    out, names = [], set()
    for i, sc in enumerate(raw):
        if not isinstance(sc, dict) or "name" not in sc or set(sc) - {"name", "options", "overrides"}:
            raise ValueError(f"{p}: scenario {i} must be a mapping with 'name' and optionally 'options', 'overrides'"
                             f" (got {sc!r})")
        if sc["name"] in names:
            raise ValueError(f"{p}: scenario name {sc['name']!r} appears twice")
        names.add(sc["name"])
        out.append(Scenario(str(sc["name"]), dict(sc.get("options") or {}), dict(sc.get("overrides") or {})))
    episodes = int(data.get("episodes", 8))
    if episodes < 1:
        raise ValueError(f"{p}: episodes = {episodes}; allowed: ≥ 1")
    return ScenarioSet(str(data.get("env_id", "auh_gym/AUHRecovery-v6")), episodes, int(data.get("seed", 0)),
                       tuple(out), str(path))


def _rms(x: list[float]) -> float | None:
    return float(math.sqrt(np.mean(np.square(x)))) if x else None


def _mean(x: Sequence[float | None]) -> float | None:
    v = [a for a in x if a is not None]
    return float(np.mean(v)) if v else None


def spectrum(x: Sequence[float], dt: float) -> tuple[np.ndarray, np.ndarray] | None:
    """One-sided spectrum S(ω) of a record by Welch's method, unit²·s/rad (∫S dω is its variance).

    Kept up to :data:`SPECTRUM_MAX_RAD_S`; None if the record is shorter than :data:`SPECTRUM_SAMPLES`.
    """
    if len(x) < SPECTRUM_SAMPLES:
        return None
    f, s_f = welch(np.asarray(x, dtype=float), fs=1.0 / dt, nperseg=SPECTRUM_SAMPLES, detrend="constant")
    omega, s_w = 2.0 * math.pi * f, s_f / (2.0 * math.pi)
    keep = omega <= SPECTRUM_MAX_RAD_S
    return omega[keep], s_w[keep]


def run_episodes(make_policy: Callable[[Any], Any], env_id: str, scenario: Scenario, episodes: int, seed: int,
                 deterministic: bool = True) -> dict[str, Any]:
    """Per-episode records of ``episodes`` seeded episodes of one scenario, run at once in one vector env.

    Episode k has seed ``seed + k``; each episode's record depends only on its own seed (the vector env's
    episodes are independent, and the baselines and SB3 policies act on each row alone), so a scenario's
    episodes may be run in chunks — ``run_episodes(..., n, seed + first)`` — anywhere, with the same records.

    Returns
    -------
    dict
        ``per_episode`` (list of records) and ``track`` (the first episode's trajectory points).
    """
    import gymnasium as gym

    over = {**scenario.overrides, "privileged": True}
    vec = gym.make_vec(env_id, num_envs=episodes, overrides=over)
    base: Any = vec.unwrapped if hasattr(vec, "unwrapped") else vec
    eng = base.engine
    n_pol = N_BASE_OBS + eng.n_act  # what the policy may see
    tol = eng.cfg.success.position_tol_m
    dt = eng.cfg.ctrl_dt_s
    policy = make_policy(vec)
    obs, _ = vec.reset(seed=seed, options=dict(scenario.options))
    j = n_pol
    live = np.ones(episodes, dtype=bool)
    start = np.ones(episodes, dtype=bool)
    arrived = np.full(episodes, np.nan)
    hold: list[dict[str, list[float]]] = [{"d": [], "z": [], "roll": [], "pitch": []} for _ in range(episodes)]
    energy = np.zeros(episodes)
    outcome: list[str] = [""] * episodes
    success = np.zeros(episodes, dtype=bool)
    tracks: list[list[list[float]]] = [[] for _ in range(episodes)]
    steps = 0
    while live.any():
        seen = obs if getattr(policy, "privileged", False) else obs[:, :n_pol]  # the oracle sees the true state
        act, _ = policy.predict(seen, episode_start=start, deterministic=deterministic)
        start[:] = False
        obs, _, term, trunc, info = vec.step(np.asarray(act, dtype=np.float32))
        steps += 1
        ship = eng.ship_motion()
        effort = eng.thrust_fraction_sq()
        for b in np.nonzero(live)[0]:
            rel = obs[b, j:j + 3].astype(float)
            d = float(np.linalg.norm(rel))
            energy[b] += effort[b] * dt
            if np.isnan(arrived[b]) and d < tol:
                arrived[b] = steps * dt
            if not np.isnan(arrived[b]):
                h = hold[b]
                h["d"].append(d)
                h["z"].append(float(rel[2]))
                h["roll"].append(math.degrees(float(obs[b, j + 6]) - ship[b, 3]))
                h["pitch"].append(math.degrees(float(obs[b, j + 7]) - ship[b, 4]))
            if steps % TRACK_EVERY == 0:
                tracks[b].append([round(steps * dt, 2), *[round(float(v), 3) for v in rel]])
            if term[b] or trunc[b]:
                live[b] = False
                outcome[b] = str(info["outcome"][b])
                success[b] = bool(info["is_success"][b])
    vec.close()
    per: list[dict[str, Any]] = []
    for k in range(episodes):
        h = hold[k]
        per.append({"seed": seed + k, "outcome": outcome[k], "success": bool(success[k]),
                    "time_to_station_s": None if np.isnan(arrived[k]) else float(arrived[k]),
                    "rms_position_m": _rms(h["d"]), "rms_heave_m": _rms(h["z"]), "rms_roll_deg": _rms(h["roll"]),
                    "rms_pitch_deg": _rms(h["pitch"]), "energy_used": float(energy[k]),
                    **_spectra(h["roll"], h["pitch"], dt)})
    return {"per_episode": per, "track": tracks[0]}


SPECTRUM_KEYS = {"roll": "roll_spectrum_deg2_s_rad", "pitch": "pitch_spectrum_deg2_s_rad"}
"""An episode record's spectra (None where it held the station too briefly)."""


def _spectra(roll: list[float], pitch: list[float], dt: float) -> dict[str, Any]:
    out: dict[str, Any] = {"spectrum_dt_s": dt}
    for name, series in (("roll", roll), ("pitch", pitch)):
        sp = spectrum(series, dt)
        out[SPECTRUM_KEYS[name]] = None if sp is None else [round(float(v), SPECTRUM_DIGITS) for v in sp[1]]
    return out


def _mean_spectra(per: Sequence[Mapping[str, Any]]) -> dict[str, Any] | None:
    """The episodes' mean relative roll and pitch spectra (of those with one), on their common frequencies."""
    have = [e for e in per if e.get(SPECTRUM_KEYS["roll"]) is not None]
    if not have:
        return None
    dt = float(have[0]["spectrum_dt_s"])
    n = len(have[0][SPECTRUM_KEYS["roll"]])
    out: dict[str, Any] = {"omega_rad_s": [round(2.0 * math.pi * i / (SPECTRUM_SAMPLES * dt), 4) for i in range(n)],
                           "episodes": len(have)}
    for name, key in SPECTRUM_KEYS.items():
        out[f"{name}_deg2_s_rad"] = [round(float(v), SPECTRUM_DIGITS) for v in np.mean([e[key] for e in have], axis=0)]
    return out


def summarize(scenario: Scenario, per: Sequence[Mapping[str, Any]], trajectory: list[list[float]]
              ) -> dict[str, Any]:
    """A scenario's results entry: its metrics from the per-episode records, and the first episode's track."""
    episodes = len(per)
    success = np.array([bool(e["success"]) for e in per])
    energy = np.array([float(e["energy_used"]) for e in per])
    outcome = [str(e["outcome"]) for e in per]
    counts: dict[str, int] = {}
    for o in outcome:
        counts[o] = counts.get(o, 0) + 1
    return {
        "options": dict(scenario.options), "overrides": dict(scenario.overrides), "episodes": episodes,
        "success_rate": float(np.mean(success)),
        "success_ci": wilson_interval(int(success.sum()), episodes),
        "time_to_station_s": _mean([e["time_to_station_s"] for e in per]),
        "rms_position_m": _mean([e["rms_position_m"] for e in per]),
        "rms_heave_m": _mean([e["rms_heave_m"] for e in per]),
        "rms_roll_deg": _mean([e["rms_roll_deg"] for e in per]),
        "rms_pitch_deg": _mean([e["rms_pitch_deg"] for e in per]),
        "energy_used": float(np.mean(energy)),
        "collisions": counts.get("hull_collision", 0), "breaches": counts.get("surface_breach", 0),
        "outcomes": counts, "spectra": _mean_spectra(per), "per_episode": list(per), "trajectory": trajectory,
    }


def wilson_interval(successes: int, n: int, z: float = Z_95) -> list[float]:
    """Wilson's score interval [low, high] of a success probability from ``successes`` of ``n`` trials.

    Unlike the normal approximation p ± z√(p(1−p)/n) it stays inside [0, 1] and does not collapse to a point at
    0 or n successes, which is where small evaluations of controllers often are.
    """
    if n <= 0 or not 0 <= successes <= n:
        raise ValueError(f"successes = {successes} of n = {n}; allowed: 0 ≤ successes ≤ n, n ≥ 1")
    p, z2 = successes / n, z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return [max(0.0, centre - half), min(1.0, centre + half)]


def run_scenario(make_policy: Callable[[Any], Any], env_id: str, scenario: Scenario, episodes: int, seed: int,
                 deterministic: bool = True) -> dict[str, Any]:
    """The metrics (and per-episode records) of one scenario: ``episodes`` seeded episodes at once."""
    r = run_episodes(make_policy, env_id, scenario, episodes, seed, deterministic)
    return summarize(scenario, r["per_episode"], r["track"])


def git_revision() -> str | None:
    """The checkout's short git revision, or None outside a git checkout."""
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=10,
                             cwd=Path(__file__).resolve().parents[1])
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


@dataclasses.dataclass(frozen=True)
class Rollouts:
    """One unit of evaluation work: episodes ``first … first + count − 1`` of one scenario."""

    scenario: Scenario
    env_id: str
    first: int
    count: int
    seed: int  # the scenario set's base seed: episode k has seed + k


def plan_rollouts(scenarios: ScenarioSet, episodes: int, seed: int, chunk_episodes: int | None = None
                  ) -> list[Rollouts]:
    """The units of an evaluation: each scenario whole, or in chunks of ``chunk_episodes`` episodes."""
    if chunk_episodes is not None and chunk_episodes < 1:
        raise ValueError(f"chunk_episodes = {chunk_episodes}; allowed: ≥ 1 (or None: whole scenarios)")
    size = episodes if chunk_episodes is None else chunk_episodes
    return [Rollouts(sc, scenarios.env_id, first, min(size, episodes - first), seed)
            for sc in scenarios.scenarios for first in range(0, episodes, size)]


def run_rollouts(make_policy: Callable[[Any], Any], unit: Rollouts) -> dict[str, Any]:
    """The records of one unit (a worker's job; see :func:`run_episodes`)."""
    return run_episodes(make_policy, unit.env_id, unit.scenario, unit.count, unit.seed + unit.first)


def evaluate(policy_name: str, make_policy: Callable[[Any], Any], scenarios: ScenarioSet, episodes: int | None = None,
             seed: int | None = None, progress: bool = True, backend: str = "local", address: str | None = None,
             chunk_episodes: int | None = None, max_retries: int = 2) -> dict[str, Any]:
    """Run every scenario; the results document (JSON-ready).

    Parameters
    ----------
    policy_name : str
        The results' ``policy``.
    make_policy : callable
        ``make_policy(vec_env)`` → a policy with SB3's ``predict``; picklable for ``backend="ray"`` (the makers
        of :func:`agents.policies.policy_factory` are).
    scenarios : ScenarioSet
        The scenario file's contents.
    episodes, seed : int, optional
        Episodes per scenario and base seed (default: the scenario file's).
    progress : bool
        Show a progress bar.
    backend : {"local", "ray"}
        ``local``: here, one unit after another (each vector env uses both cores); ``ray``: one Ray task per
        unit. The document is the same (but for ``wall_time_s``) for the same seeds.
    address : str, optional
        The Ray cluster (see :func:`auh_runner.distributed.ray_session`).
    chunk_episodes : int, optional
        Split each scenario's episodes into units of this many (default: one unit per scenario).
    max_retries : int
        Retries of a failed unit.
    """
    import functools

    check_backend(backend)
    n = episodes if episodes is not None else scenarios.episodes
    s = seed if seed is not None else scenarios.seed
    if n < 1:
        raise ValueError(f"episodes = {n}; allowed: ≥ 1")
    t0 = time.perf_counter()
    units = plan_rollouts(scenarios, n, s, chunk_episodes)
    done: dict[tuple[str, int], dict[str, Any]] = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(units), desc=f"evaluate {policy_name} ({backend})", unit="unit")
    labels = [f"{u.scenario.name}[{u.first}:{u.first + u.count}]" for u in units]
    for i, rec in map_unordered(functools.partial(run_rollouts, make_policy), units, backend=backend,
                                address=address, max_retries=max_retries, labels=labels):
        done[(units[i].scenario.name, units[i].first)] = rec
        if bar is not None:
            bar.set_postfix_str(labels[i])
            bar.update(1)
    if bar is not None:
        bar.close()
    results: dict[str, Any] = {}
    for sc in scenarios.scenarios:  # assembled in the scenario file's and the episodes' order
        parts = [done[(u.scenario.name, u.first)] for u in units if u.scenario.name == sc.name]
        results[sc.name] = summarize(sc, [e for r in parts for e in r["per_episode"]], parts[0]["track"])
    overall: dict[str, Any] = {k: _mean([r[k] for r in results.values()]) for k in METRICS}
    every_episode = [e for r in results.values() for e in r["per_episode"]]
    overall["success_ci"] = wilson_interval(sum(bool(e["success"]) for e in every_episode), len(every_episode))
    overall["collisions"] = sum(r["collisions"] for r in results.values())
    overall["breaches"] = sum(r["breaches"] for r in results.values())
    return {"policy": policy_name, "privileged": bool(getattr(make_policy, "privileged", False)),
            "env_id": scenarios.env_id, "scenario_file": scenarios.path, "episodes": n,
            "seed": s, "git_revision": git_revision(), "wall_time_s": round(time.perf_counter() - t0, 1),
            "overall": overall, "scenarios": results}


def write_json(doc: Mapping[str, Any], out: str | Path) -> Path:
    """Write atomically (a temp file in the same folder, then rename)."""
    return atomic_write(out, lambda fh: json.dump(doc, fh, indent=1))
