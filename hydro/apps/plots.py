"""Figures people put in papers: RAO panels, station maps (matplotlib, Agg backend)."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from hydro.atomic import atomic_path
from hydro.constants import DOF_NAMES
from hydro.freq.stations import ranked

ZERO_RAO = 1e-9
"""RAO amplitudes (m/m or rad/m) below this are round-off, shown as zero."""


def _plt() -> Any:
    import matplotlib

    if not os.environ.get("DISPLAY"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, bbox_inches="tight")
    _plt().close(fig)
    return path


def plot_raos(omegas: np.ndarray, curves: dict[str, np.ndarray], title: str, path: Path,
              dofs: tuple[str, ...] = DOF_NAMES) -> Path:
    """Amplitude of each DOF's RAO against ω; ``curves`` maps a label to complex RAOs (n_omega, 6)."""
    plt = _plt()
    n = len(dofs)
    ncol = 3 if n > 4 else 2
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), squeeze=False, sharex=True)
    for ax, dof in zip(axes.flat, dofs, strict=False):
        i = DOF_NAMES.index(dof)
        rot = i > 2
        peak = max(float(np.abs(r[:, i]).max()) for r in curves.values())
        for label, r in curves.items():
            ax.plot(omegas, np.abs(r[:, i]) * (180 / math.pi if rot else 1.0), marker=".", label=label)
        if peak < ZERO_RAO:  # numerically zero (yaw of a body of revolution): do not plot round-off magnified
            ax.set_ylim(-0.05, 1.0)
            ax.text(0.5, 0.5, "zero (round-off)", transform=ax.transAxes, ha="center", color="grey")
        ax.set_title(dof)
        ax.set_ylabel("deg/m" if rot else "m/m")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("ω (rad/s)")
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_station_map(res: dict[str, np.ndarray], db: Any, title: str, path: Path) -> Path:
    """Colour map of the rim-motion index over candidate stations, the hull drawn, the best five marked."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    x, y, v = res["x"], res["y"], res["rim_index"]
    mesh = ax.pcolormesh(x, y, v.T, shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="significant rim motion (m)")
    length, beam = db.cfg.ship.length_m, db.cfg.ship.beam_m
    ax.add_patch(plt.Rectangle((-length / 2, -beam / 2), length, beam, fill=False, ec="w", lw=2))
    ax.annotate("bow →", (length / 2, 0), color="w", ha="right", va="center", fontsize=8)

    for n, (bx, by, _) in enumerate(ranked(res)[:5], start=1):
        ax.plot(bx, by, "r*", ms=10)
        ax.annotate(str(n), (bx, by), color="r", xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("x, ship frame (m)")
    ax.set_ylabel("y, ship frame (m)")
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    return _save(fig, path)


def plot_lines(xs: np.ndarray, series: dict[str, np.ndarray], xlabel: str, ylabel: str, title: str, path: Path
               ) -> Path:
    """A simple line plot of several labelled series against one x axis."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.0))
    for label, s in series.items():
        ax.plot(xs, s, marker="." if len(xs) <= 200 else None, lw=1.0, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return _save(fig, path)


def plot_records(t: np.ndarray, records: dict[str, np.ndarray], title: str, path: Path) -> Path:
    """Six-DOF motion records (len(t), 6) against time; translations in m, rotations in deg."""
    plt = _plt()
    fig, axes = plt.subplots(3, 2, figsize=(11, 7.5), sharex=True)
    for i, (ax, dof) in enumerate(zip(axes.T.flat, DOF_NAMES, strict=True)):
        for label, r in records.items():
            ax.plot(t, r[:, i] * (180 / math.pi if i > 2 else 1.0), lw=0.8, label=label)
        ax.set_title(dof, fontsize=9)
        ax.set_ylabel("deg" if i > 2 else "m")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_drift(omegas: np.ndarray, curves: dict[str, np.ndarray], title: str, path: Path) -> Path:
    """Mean drift load per DOF against ω; ``curves`` maps a label to loads (n_omega, 6), N/m² and N·m/m²."""
    plt = _plt()
    fig, axes = plt.subplots(2, 3, figsize=(12.6, 6.0), sharex=True)
    for ax, (i, dof) in zip(axes.flat, enumerate(DOF_NAMES), strict=True):
        for label, loads in curves.items():
            ax.plot(omegas, loads[:, i], marker=".", label=label)
        ax.axhline(0.0, color="grey", lw=0.6)
        ax.set_title(("F" if i < 3 else "M") + f" {dof}")
        ax.set_ylabel("N·m/m²" if i > 2 else "N/m²")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("ω (rad/s)")
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, path)
