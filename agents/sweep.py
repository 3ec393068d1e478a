"""Training sweeps: every (hyperparameter grid point × seed) trained, evaluated and ranked in one leaderboard.

A trial is one ``auh train`` run with the grid point's hyperparameters applied over the config's, followed by
one ``auh evaluate`` of its policy on the sweep's scenario set (the same scenarios and seeds for every trial).
Trials run on the local machine or as Ray tasks (:mod:`auh_runner.distributed`); each trains in a temporary folder
on its worker and sends its run folder back (model, statistics, curves, evaluation; not the TensorBoard logs
or checkpoints), which this process writes into the sweep folder — so a cluster needs no shared disk.

The sweep folder::

    OUT/sweep.json            the sweep's arguments, and every trial's parameters, seed and overall metrics
    OUT/sweep.csv             one row per trial: trial, seed, <grid keys>, <metric keys>, train_seconds
    OUT/sweep.md              the leaderboard of all trials and the mean ± std over seeds per grid point
    OUT/*.png                 the leaderboard plots (:func:`agents.leaderboard.plots`)
    OUT/trials/<trial>/       its run folder, trial.json (its spec) and eval.json (`auh evaluate`'s document)

A trial whose ``eval.json`` exists (with the same spec) is not run again: a stopped sweep resumes.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import itertools
import json
import math
import os
import shutil
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.evaluate import METRICS, ScenarioSet, evaluate, write_json
from agents.leaderboard import markdown, plots
from agents.policies import policy_factory
from agents.train import TrainArgs, apply_overrides, load_hyperparams, train
from auh_runner.distributed import check_backend, map_unordered
from hydro.atomic import atomic_text

SKIP_DIRS = ("tb", "checkpoints")
"""Run-folder parts a trial does not send back (large, and not needed to compare or use the policy)."""


@dataclasses.dataclass(frozen=True)
class Trial:
    """One training run of a sweep and the evaluation of its policy."""

    name: str
    algo: str
    env_id: str
    config: str | None
    params: tuple[tuple[str, Any], ...]  # the grid point: (dotted key, value) pairs
    seed: int
    timesteps: int | None
    n_envs: int | None
    eval_every: int
    eval_episodes: int
    torch_threads: int

    def spec(self) -> dict[str, Any]:
        """JSON-ready description (kept as ``trial.json``; a resumed sweep checks it)."""
        d = dataclasses.asdict(self)
        d["params"] = dict(self.params)
        return d

    @property
    def label(self) -> str:
        """The trial's policy name in the leaderboard: algorithm, grid point and seed."""
        p = ",".join(f"{k}={_short(v)}" for k, v in self.params)
        return f"{self.algo}[{p}] seed {self.seed}" if p else f"{self.algo} seed {self.seed}"


def _short(v: Any) -> str:
    return json.dumps(v, separators=(",", ":")) if isinstance(v, list | dict) else str(v)


def parse_grid(items: Sequence[str]) -> dict[str, list[Any]]:
    """``KEY=V1,V2,…`` items (or ``KEY=[V1, V2]`` as YAML) → {key: values}; values are read as YAML scalars.

    ``policy_kwargs.net_arch=[[64,64],[128,128]]`` sweeps a nested key over lists.
    """
    grid: dict[str, list[Any]] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key, raw = key.strip(), raw.strip()
        if not sep or not key or not raw:
            raise ValueError(f"--grid item {item!r}; allowed: KEY=V1,V2,... or KEY=[V1, V2, ...]")
        if key in grid:
            raise ValueError(f"--grid key {key!r} appears twice")
        try:
            parsed = yaml.safe_load(raw) if raw.startswith("[") else [yaml.safe_load(v) for v in raw.split(",")]
            values = _numbers(parsed)
        except yaml.YAMLError as exc:
            raise ValueError(f"--grid item {item!r}: its values are not YAML ({exc})") from exc
        if not isinstance(values, list) or not values or any(v is None for v in values):
            raise ValueError(f"--grid item {item!r}: needs one or more values")
        grid[key] = values
    return grid


def _numbers(v: Any) -> Any:
    """YAML 1.1 reads ``1e-3`` as a string; a string that is a number becomes one (in lists and maps too)."""
    if isinstance(v, list):
        return [_numbers(x) for x in v]
    if isinstance(v, dict):
        return {k: _numbers(x) for k, x in v.items()}
    if isinstance(v, str):
        for cast in (int, float):
            try:
                return cast(v)
            except ValueError:
                pass
    return v


def plan_trials(algo: str, seeds: Sequence[int], grid: dict[str, list[Any]], env_id: str = "auh_gym/AUHRecovery-v6",
                config: str | None = None, timesteps: int | None = None, n_envs: int | None = None,
                eval_every: int = 50_000, eval_episodes: int = 16, torch_threads: int = 1) -> list[Trial]:
    """Every grid point × seed; the hyperparameters of each are checked here, before anything runs."""
    if not seeds:
        raise ValueError("seeds = []; allowed: one or more integers")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds = {list(seeds)}: a seed appears twice")
    if torch_threads < 1:
        raise ValueError(f"torch_threads = {torch_threads}; allowed: ≥ 1")
    base = load_hyperparams(algo, env_id, config)
    keys = list(grid)
    points = [tuple(zip(keys, combo, strict=True)) for combo in itertools.product(*(grid[k] for k in keys))]
    trials = []
    for g, point in enumerate(points):
        apply_overrides(algo, base, dict(point))  # raises on an unknown key
        for seed in seeds:
            name = f"{algo}_g{g:02d}_seed{seed}" if keys else f"{algo}_seed{seed}"
            trials.append(Trial(name, algo, env_id, config, point, int(seed), timesteps, n_envs, eval_every,
                                eval_episodes, torch_threads))
    return trials


def _pack(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.relative_to(folder).parts[0] not in SKIP_DIRS}


def run_trial(item: tuple[Trial, ScenarioSet, int | None]) -> dict[str, Any]:
    """Train and evaluate one trial in a temporary folder (a worker's job); return its files and results."""
    trial, scenarios, episodes = item
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="auh-trial-") as tmp:
        run = Path(tmp) / trial.name
        train(TrainArgs(algo=trial.algo, env_id=trial.env_id, config=trial.config, timesteps=trial.timesteps,
                        seed=trial.seed, n_envs=trial.n_envs, out=str(run), eval_every=trial.eval_every,
                        eval_episodes=trial.eval_episodes, checkpoint_every=10**12, progress=False,
                        hyperparams=dict(trial.params), torch_threads=trial.torch_threads))
        train_s = time.perf_counter() - t0
        _, make = policy_factory(str(run))
        doc = evaluate(trial.label, make, scenarios, episodes=episodes, progress=False)
        files = _pack(run)
    return {"eval": doc, "files": files, "train_seconds": round(train_s, 1)}


def _write_trial(folder: Path, trial: Trial, result: dict[str, Any]) -> None:
    """The trial's folder, whole or not at all (written beside it, then renamed)."""
    tmp = folder.with_name(f".{folder.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    for rel, data in result["files"].items():
        (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp / rel).write_bytes(data)
    write_json({**trial.spec(), "train_seconds": result["train_seconds"]}, tmp / "trial.json")
    write_json(result["eval"], tmp / "eval.json")
    shutil.rmtree(folder, ignore_errors=True)
    os.replace(tmp, folder)


def _finished(folder: Path, trial: Trial) -> bool:
    if not (folder / "eval.json").is_file() or not (folder / "trial.json").is_file():
        return False
    saved = json.loads((folder / "trial.json").read_text())
    saved.pop("train_seconds", None)
    if saved != json.loads(json.dumps(trial.spec())):
        raise ValueError(f"{folder} holds a trial with another spec ({saved}); sweep into a new --out folder")
    return True


def sweep(trials: Sequence[Trial], scenarios: ScenarioSet, out: str | Path, episodes: int | None = None,
          backend: str = "local", jobs: int = 1, address: str | None = None, max_retries: int = 2,
          progress: bool = True) -> dict[str, Any]:
    """Run the trials not yet finished in ``out``, then write the sweep's files; return ``sweep.json``'s content.

    Parameters
    ----------
    trials : sequence of Trial
        From :func:`plan_trials`.
    scenarios : ScenarioSet
        The evaluation scenarios (the same for every trial).
    out : path
        The sweep folder.
    episodes : int, optional
        Episodes per scenario (default: the scenario file's).
    backend : {"local", "ray"}
        ``local``: ``jobs`` processes here; ``ray``: one Ray task per trial, reserving ``torch_threads`` CPUs.
    jobs : int
        Local processes.
    address : str, optional
        The Ray cluster (see :func:`auh_runner.distributed.ray_session`).
    max_retries : int
        Retries of a failed trial.
    progress : bool
        Show a progress bar.
    """
    check_backend(backend)
    other = sorted({t.env_id for t in trials} - {scenarios.env_id})
    if other:
        raise ValueError(f"the trials train on {other} but the scenario file {scenarios.path} evaluates "
                         f"{scenarios.env_id!r}; give --scenarios a file of the same env id")
    out = Path(out)
    (out / "trials").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    todo = [t for t in trials if not _finished(out / "trials" / t.name, t)]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(trials), initial=len(trials) - len(todo), desc=f"sweep ({backend})", unit="trial")
    cpus = float(max(t.torch_threads for t in trials)) if trials else 1.0
    for i, result in map_unordered(run_trial, [(t, scenarios, episodes) for t in todo], backend=backend, jobs=jobs,
                                   address=address, cpus_per_task=cpus, max_retries=max_retries,
                                   labels=[t.name for t in todo]):
        _write_trial(out / "trials" / todo[i].name, todo[i], result)
        if bar is not None:
            bar.set_postfix_str(f"{todo[i].name}: success {result['eval']['overall']['success_rate']:.2f}")
            bar.update(1)
    if bar is not None:
        bar.close()
    return write_sweep(trials, out, backend=backend, wall_time_s=time.perf_counter() - t0)


def write_sweep(trials: Sequence[Trial], out: Path, backend: str = "local", wall_time_s: float = 0.0
                ) -> dict[str, Any]:
    """``sweep.json``, ``sweep.csv``, ``sweep.md`` and the plots, from the finished trials in ``out``."""
    docs, rows = [], []
    keys = list(dict(trials[0].params)) if trials else []
    for t in trials:
        folder = out / "trials" / t.name
        doc = json.loads((folder / "eval.json").read_text())
        spec = json.loads((folder / "trial.json").read_text())
        docs.append(doc)
        rows.append({"trial": t.name, "seed": t.seed, "params": dict(t.params), "run": str(folder),
                     "train_seconds": spec.get("train_seconds"), "overall": doc["overall"]})
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(json.dumps(r["params"], sort_keys=True), []).append(r)
    by_params = []
    for g in groups.values():
        stats: dict[str, Any] = {}
        for k in METRICS:
            v = [r["overall"][k] for r in g if r["overall"][k] is not None]
            stats[k] = {"mean": float(np.mean(v)) if v else None,
                        "std": float(np.std(v, ddof=1)) if len(v) > 1 else None, "n": len(v)}
        by_params.append({"params": g[0]["params"], "seeds": [r["seed"] for r in g], "metrics": stats})
    by_params.sort(key=lambda b: (-(b["metrics"]["success_rate"]["mean"] or 0.0),
                                  b["metrics"]["rms_position_m"]["mean"] or math.inf))
    first = trials[0] if trials else None
    doc = {"algo": first.algo if first else None, "env_id": first.env_id if first else None,
           "config": first.config if first else None, "grid_keys": keys, "backend": backend,
           "scenario_file": docs[0]["scenario_file"] if docs else None, "wall_time_s": round(wall_time_s, 1),
           "trials": rows, "by_params": by_params}
    write_json(doc, out / "sweep.json")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["trial", "seed", *keys, *METRICS, "train_seconds"])
    for r in rows:
        w.writerow([r["trial"], r["seed"], *[_short(r["params"][k]) for k in keys],
                    *["" if r["overall"][k] is None else r["overall"][k] for k in METRICS], r["train_seconds"]])
    atomic_text(out / "sweep.csv", buf.getvalue())
    md = ["# Sweep leaderboard", "", f"{len(rows)} trials of {doc['algo']} on {doc['env_id']}, evaluated on "
          f"{doc['scenario_file']}.", "", markdown(docs) if docs else "(no trials)", "",
          "## Grid points (mean ± std over seeds)", "",
          "| grid point | seeds | " + " | ".join(METRICS) + " |", "|---" * (len(METRICS) + 2) + "|"]
    for b in by_params:
        cells = [_mean_std(b["metrics"][k]) for k in METRICS]
        point = ", ".join(f"{k}={_short(v)}" for k, v in b["params"].items()) or "(config)"
        md.append(f"| {point} | {len(b['seeds'])} | " + " | ".join(cells) + " |")
    figs = plots(docs, out) if docs else []
    md += [""] + [f"![{f.stem}]({f.name})" for f in figs]
    atomic_text(out / "sweep.md", "\n".join(md) + "\n")
    return doc


def _mean_std(s: dict[str, Any]) -> str:
    if s["mean"] is None:
        return "—"
    return f"{s['mean']:.3g}" + ("" if s["std"] is None else f" ± {s['std']:.2g}")
