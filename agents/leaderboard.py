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


def label(d: dict[str, Any]) -> str:
    """A results document's name in tables and legends: a privileged policy (the oracle) is marked so."""
    return f"{d['policy']} (privileged)" if d.get("privileged") else str(d["policy"])


def _fmt(key: str, v: Any, ci: Sequence[float] | None = None) -> str:
    if v is None:
        return "—"
    if key == "success_rate":
        return f"{100 * v:.0f} %" + (f" [{100 * ci[0]:.0f}–{100 * ci[1]:.0f}]" if ci else "")
    if key in ("collisions", "breaches"):
        return str(int(v))
    return f"{v:.2f}" if abs(v) < 100 else f"{v:.0f}"


def markdown(docs: Sequence[dict[str, Any]]) -> str:
    """The overall table (best success first) and one success-rate table per scenario."""
    order = sorted(docs, key=lambda d: (bool(d.get("privileged")), -(d["overall"]["success_rate"] or 0.0),
                                        d["overall"]["rms_position_m"] or 9e9))  # the privileged rows last
    lines = ["| policy | " + " | ".join(HEADERS[k] for k in METRICS) + " |",
             "|---" * (len(METRICS) + 1) + "|"]
    for d in order:
        ov = d["overall"]
        lines.append(f"| {label(d)} | " + " | ".join(_fmt(k, ov.get(k), ov.get("success_ci") if k == "success_rate"
                                                             else None) for k in METRICS) + " |")
    names = list(order[0]["scenarios"])
    lines += ["", "Success rate and RMS position at the station, per scenario:", "",
              "| scenario | " + " | ".join(label(d) for d in order) + " |", "|---" * (len(order) + 1) + "|"]
    for n in names:
        cells = []
        for d in order:
            r = d["scenarios"].get(n)
            cells.append("—" if r is None else f"{_fmt('success_rate', r['success_rate'], r.get('success_ci'))}, "
                                                f"{_fmt('rms_position_m', r['rms_position_m'])} m")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    e = order[0]
    lines += ["", f"{e['episodes']} episodes per scenario, seeds {e['seed']}…{e['seed'] + e['episodes'] - 1}, "
              f"scenario set `{e['scenario_file']}`; success with its Wilson 95 % interval [low–high] where the "
              "results carry it."]
    if any(d.get("privileged") for d in docs):
        lines += ["", "A *(privileged)* row reads the env's true state, not the sensors: it bounds what these "
                  "actuators and this design reach, and is no controller a vehicle could run."]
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
            ax.plot(tr[:, 1], tr[:, 2], lw=1.2, label=label(d))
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
    written.append(_success_plot(docs, names, out / "success.png"))
    spectra = _spectra_plot(docs, names, out / "roll_pitch_spectra.png")
    if spectra is not None:
        written.append(spectra)
    keys = ("success_rate", "rms_position_m", "rms_heave_m", "rms_roll_deg", "rms_pitch_deg", "energy_used")
    fig, axes = plt.subplots(len(keys), 1, figsize=(max(8, 0.9 * len(names)), 2.0 * len(keys)), sharex=True)
    x = np.arange(len(names))
    w = 0.8 / len(docs)
    for ax, k in zip(axes, keys, strict=True):
        for i, d in enumerate(docs):
            vals = [d["scenarios"][n][k] for n in names]
            ax.bar(x + i * w, [np.nan if v is None else v for v in vals], w, label=label(d))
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


def _success_plot(docs: Sequence[dict[str, Any]], names: list[str], path: Path) -> Path:
    """Success by scenario (and overall) with each result's Wilson 95 % interval as an error bar."""
    import matplotlib.pyplot as plt
    import numpy as np

    rows = [*names, "overall"]
    fig, ax = plt.subplots(figsize=(max(8, 0.9 * len(rows)), 3.6))
    x = np.arange(len(rows))
    w = 0.8 / len(docs)
    for i, d in enumerate(docs):
        res = [d["scenarios"][n] for n in names] + [d["overall"]]
        rate = np.array([100 * (r["success_rate"] or 0.0) for r in res])
        ci = [r.get("success_ci") for r in res]
        lo = np.array([rate[j] - 100 * c[0] if c else 0.0 for j, c in enumerate(ci)])
        hi = np.array([100 * c[1] - rate[j] if c else 0.0 for j, c in enumerate(ci)])
        ax.bar(x + i * w, rate, w, yerr=np.vstack([lo, hi]), capsize=2, label=label(d))
    ax.set_xticks(x + 0.4 - w / 2, rows, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("success (%)")
    ax.set_ylim(0, 105)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=len(docs))
    ax.set_title(f"success by scenario, Wilson 95 % intervals ({docs[0]['episodes']} episodes each)", fontsize=10)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path


def _spectra_plot(docs: Sequence[dict[str, Any]], names: list[str], path: Path) -> Path | None:
    """Mean spectra of the roll and pitch relative to the ship at the station, per scenario (None: no spectra)."""
    import matplotlib.pyplot as plt
    import numpy as np

    have = [n for n in names if any((d["scenarios"][n].get("spectra") or None) for d in docs)]
    if not have:
        return None
    ncol = min(len(have), 5)
    nrow = int(np.ceil(len(have) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 2.8 * nrow), squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, n in zip(axes.flat, have, strict=False):
        for i, d in enumerate(docs):
            sp = d["scenarios"][n].get("spectra")
            if not sp:
                continue
            c = colors[i % len(colors)]
            ax.plot(sp["omega_rad_s"], sp["roll_deg2_s_rad"], color=c, lw=1.2, label=f"{label(d)} roll")
            ax.plot(sp["omega_rad_s"], sp["pitch_deg2_s_rad"], color=c, lw=1.0, ls="--", label=f"{label(d)} pitch")
        ax.set_title(n, fontsize=9)
        ax.set_xlabel("ω (rad/s)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(have):]:
        ax.axis("off")
    axes.flat[0].set_ylabel("S (deg²·s/rad)", fontsize=8)
    axes.flat[0].legend(fontsize=6)
    fig.suptitle("roll (solid) and pitch (dashed) relative to the ship, at the station: mean spectra of the episodes "
                 "that held it ≥ 25.6 s", fontsize=10)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path
