"""Station maps: the AUH's significant response on a grid of candidate recovery stations around the ship.

A station is ranked by the significant motion of the AUH's rim (:func:`rim_motion_index`): where the rim moves
least, a docking cone meets it most gently.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from hydro.atomic import atomic_path
from hydro.bem.database import HydroDatabase
from hydro.constants import DOF_NAMES
from hydro.freq.rao import ExtraDamping, auh_rao, ship_rao, significant_response
from hydro.sea.spectra import spectrum


def rim_motion_index(sig: np.ndarray, radius: float) -> float:
    """Significant motion (m) of the AUH's rim: √(σx² + σy² + σz² + R²(σφ² + σθ²)) of the 4√m0 values."""
    return float(np.sqrt(sig[0] ** 2 + sig[1] ** 2 + sig[2] ** 2 + radius**2 * (sig[3] ** 2 + sig[4] ** 2)))


def station_map(db: HydroDatabase, xs: np.ndarray, ys: np.ndarray, z: float, heading: float, hs_m: float,
                tp_s: float, spectrum_name: str = "pm", damping: ExtraDamping | None = None,
                progress: bool = True) -> dict[str, np.ndarray]:
    """Significant response of the AUH on a grid of candidate stations at depth z in one sea state.

    Returns ``{"x": (nx,), "y": (ny,), "significant": (nx, ny, 6), "rim_index": (nx, ny), "valid": (nx, ny)}``;
    positions the AUH cannot take (inside the hull) are marked invalid and NaN.
    """
    omegas = db.omegas
    s = spectrum(spectrum_name, omegas, hs_m, tp_s)
    sig = np.full((len(xs), len(ys), 6), np.nan)
    rim = np.full((len(xs), len(ys)), np.nan)
    valid = np.zeros((len(xs), len(ys)), dtype=bool)
    ship_raos = np.array([ship_rao(db, w, heading) for w in omegas])
    for i, x in enumerate(tqdm(xs, desc="station map", disable=not progress)):
        for j, y in enumerate(ys):
            try:
                db.check_position((x, y, z))
            except ValueError:
                continue
            r = np.array([auh_rao(db, (x, y, z), w, heading, damping=damping, ship_xi=sr)
                          for w, sr in zip(omegas, ship_raos, strict=True)])
            sig[i, j] = significant_response(omegas, r, s)
            rim[i, j] = rim_motion_index(sig[i, j], db.auh.radius)
            valid[i, j] = True
    return {"x": np.asarray(xs), "y": np.asarray(ys), "significant": sig, "rim_index": rim, "valid": valid}


def ranked(res: dict[str, np.ndarray]) -> list[tuple[float, float, float]]:
    """Valid stations sorted by the rim-motion index, best first."""
    rows = [(float(x), float(y), float(res["rim_index"][i, j])) for i, x in enumerate(res["x"])
            for j, y in enumerate(res["y"]) if res["valid"][i, j]]
    return sorted(rows, key=lambda r: r[2])


def write_station_csv(path: Path, res: dict[str, np.ndarray]) -> Path:
    """CSV of the station map, ranked: rank, x_m, y_m, rim_index_m, sig_<dof> (m or deg)."""
    xi = {float(x): i for i, x in enumerate(res["x"])}
    yi = {float(y): j for j, y in enumerate(res["y"])}
    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["rank", "x_m", "y_m", "rim_index_m"] + [f"sig_{d}_{'deg' if i > 2 else 'm'}"
                                                             for i, d in enumerate(DOF_NAMES)])
        for n, (x, y, v) in enumerate(ranked(res), start=1):
            sig = res["significant"][xi[x], yi[y]]
            vals = [sig[i] * (180 / math.pi if i > 2 else 1.0) for i in range(6)]
            w.writerow([n, f"{x:g}", f"{y:g}", f"{v:.5g}"] + [f"{s:.5g}" for s in vals])
    return path
