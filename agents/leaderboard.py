"""The leaderboard: several evaluation results side by side, as a Markdown table and plots."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from agents.evaluate import METRICS
from hydro.atomic import atomic_path

HEADERS = {"success_rate": "success", "time_to_station_s": "time to station (s)",
           "rms_position_m": "RMS position (m)", "rms_heave_m": "RMS heave (m)", "rms_roll_deg": "RMS roll (°)",
           "rms_pitch_deg": "RMS pitch (°)", "energy_used": "energy (s)", "collisions": "collisions",
           "breaches": "breaches"}


def load_results(paths: Sequence[str | Path]) -> list[dict[str, Any]]:
    """Results documents of ``auh evaluate``; each must hold the metric keys."""
    docs = []
    for p in paths:
        path = Path(p)
        if not path.is_file():
            raise FileNotFoundError(f"results file {path} not found")
        doc = json.loads(path.read_text())
        if not isinstance(doc, dict) or "scenarios" not in doc or "overall" not in doc:
            raise ValueError(f"{path} is not a results file of `auh evaluate` (no 'scenarios'/'overall')")
        docs.append(doc)
    sets = {d.get("scenario_file") for d in docs}
    if len(sets) > 1:
        raise ValueError(f"the results come from different scenario sets {sorted(map(str, sets))}; compare like "
                         "with like")
    return docs


def _fmt(key: str, v: Any) -> str:
    if v is None:
        return "—"
    if key == "success_rate":
        return f"{100 * v:.0f} %"
    if key in ("collisions", "breaches"):
        return str(int(v))
    return f"{v:.2f}" if abs(v) < 100 else f"{v:.0f}"


def markdown(docs: Sequence[dict[str, Any]]) -> str:
    """The overall table (best success first) and one success-rate table per scenario."""
    order = sorted(docs, key=lambda d: (-(d["overall"]["success_rate"] or 0.0), d["overall"]["rms_position_m"] or 9e9))
    lines = ["| policy | " + " | ".join(HEADERS[k] for k in METRICS) + " |",
             "|---" * (len(METRICS) + 1) + "|"]
    for d in order:
        lines.append(f"| {d['policy']} | " + " | ".join(_fmt(k, d["overall"].get(k)) for k in METRICS) + " |")
    names = list(order[0]["scenarios"])
    lines += ["", "Success rate and RMS position at the station, per scenario:", "",
              "| scenario | " + " | ".join(d["policy"] for d in order) + " |", "|---" * (len(order) + 1) + "|"]
    for n in names:
        cells = []
        for d in order:
            r = d["scenarios"].get(n)
            cells.append("—" if r is None else f"{_fmt('success_rate', r['success_rate'])}, "
                                                f"{_fmt('rms_position_m', r['rms_position_m'])} m")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    e = order[0]
    lines += ["", f"{e['episodes']} episodes per scenario, seeds {e['seed']}…{e['seed'] + e['episodes'] - 1}, "
              f"scenario set `{e['scenario_file']}`."]
    return "\n".join(lines) + "\n"


def plots(docs: Sequence[dict[str, Any]], out_dir: str | Path) -> list[Path]:
    """Trajectories (top and side view of each scenario's first episode) and the motion at the station."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = list(docs[0]["scenarios"])
    written = []
    ncol = min(len(names), 5)
    nrow = int(np.ceil(len(names) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 3.0 * nrow), squeeze=False)
    for ax, n in zip(axes.flat, names, strict=False):
        for d in docs:
            tr = np.array(d["scenarios"][n]["trajectory"] or [[0, np.nan, np.nan, np.nan]])
            ax.plot(tr[:, 1], tr[:, 2], lw=1.2, label=d["policy"])
        ax.plot(0, 0, "k+", ms=10)
        ax.set_title(n, fontsize=9)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
    for ax in axes.flat[len(names):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("first episode of each scenario: position relative to the station (ship frame, m; + = station)")
    fig.tight_layout()
    p = out / "trajectories.png"
    with atomic_path(p) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    written.append(p)
    keys = ("success_rate", "rms_position_m", "rms_heave_m", "rms_roll_deg", "rms_pitch_deg", "energy_used")
    fig, axes = plt.subplots(len(keys), 1, figsize=(max(8, 0.9 * len(names)), 2.0 * len(keys)), sharex=True)
    x = np.arange(len(names))
    w = 0.8 / len(docs)
    for ax, k in zip(axes, keys, strict=True):
        for i, d in enumerate(docs):
            vals = [d["scenarios"][n][k] for n in names]
            ax.bar(x + i * w, [np.nan if v is None else v for v in vals], w, label=d["policy"])
        ax.set_ylabel(HEADERS[k], fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=7, ncol=len(docs))
    axes[-1].set_xticks(x + 0.4 - w / 2, names, rotation=30, ha="right", fontsize=8)
    fig.suptitle("success and motion at the station, per scenario")
    fig.tight_layout()
    p = out / "station_motion.png"
    with atomic_path(p) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    written.append(p)
    return written
