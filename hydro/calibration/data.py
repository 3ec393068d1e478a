"""Measured data: RAO tables and time series as CSV, read into :class:`Observations` (SI inside).

RAO table columns: ``period_s`` or ``omega_rad_s``; optional ``wave_height_m``; ``dof``; ``rao``; ``unit``
(``m/m``, ``deg/m``, ``rad/m``); optional ``phase_deg`` (our e^{+iωt} convention: the motion is
|RAO| a cos(ωt + phase) when the wave at the AUH's CG is a cos ωt) and ``sigma`` (standard deviation of
``rao`` in its own unit). Time-series columns: ``t_s``, ``eta_m`` (the wave at the AUH), motions named
``<dof>_m`` / ``<dof>_deg`` / ``<dof>_rad``, optionally ``run`` to hold several regular-wave runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np
import pandas as pd

from hydro.atomic import atomic_write
from hydro.calibration.case import CaseConfig
from hydro.constants import DOF_NAMES

UNITS = {"m/m": 1.0, "deg/m": math.pi / 180.0, "rad/m": 1.0}
"""Accepted RAO units and their factor to SI (m/m, rad/m)."""
ROTATION_DOFS = ("roll", "pitch", "yaw")
MIN_CYCLES = 3
"""Fewest whole wave cycles a time-series run needs (the uncertainty comes from the spread across cycles)."""


@dataclass(frozen=True)
class Observations:
    """Measured RAOs at n conditions, SI (m/m, rad/m)."""

    omega: np.ndarray
    """(n,) rad/s."""
    wave_height: np.ndarray
    """(n,) m; NaN where the data do not say (the case's nominal height is used)."""
    dof: np.ndarray
    """(n,) DOF index."""
    value: np.ndarray
    """(n,) complex RAO where ``has_phase``, else its amplitude (real)."""
    has_phase: np.ndarray
    """(n,) bool."""
    sigma: np.ndarray
    """(n,) standard deviation of the RAO (per component of the complex RAO), SI."""
    unit: tuple[str, ...]
    """The data's own unit per row (for reports)."""

    @property
    def n(self) -> int:
        """Number of conditions."""
        return len(self.omega)

    @property
    def period_s(self) -> np.ndarray:
        """Wave periods in s."""
        return 2.0 * math.pi / self.omega

    @property
    def amplitude(self) -> np.ndarray:
        """|RAO| (n,), SI."""
        return np.abs(self.value)

    def subset(self, idx: np.ndarray) -> Observations:
        """The observations at row indices ``idx`` (repeats allowed: bootstrap)."""
        return Observations(self.omega[idx], self.wave_height[idx], self.dof[idx], self.value[idx],
                            self.has_phase[idx], self.sigma[idx], tuple(self.unit[i] for i in idx))

    def to_si_factor(self) -> np.ndarray:
        """Factor from the data's unit to SI per row."""
        return np.array([UNITS[u] for u in self.unit])


def _fail(path: str, msg: str) -> None:
    raise ValueError(f"{path}: {msg}")


def default_sigma(case: CaseConfig, dof: np.ndarray, amplitude_si: np.ndarray) -> np.ndarray:
    """The case's assumed uncertainty (SI): absolute per unit kind and relative, in quadrature."""
    m = case.measurement
    rot = np.isin(dof, [DOF_NAMES.index(d) for d in ROTATION_DOFS])
    absolute = np.where(rot, math.radians(m.sigma_deg_m), m.sigma_m_m)
    return np.sqrt(absolute**2 + (m.sigma_rel * amplitude_si) ** 2)


def read_rao_table(path: str | Path, case: CaseConfig) -> Observations:
    """Read and validate a measured RAO table (see the module docstring for the columns)."""
    p = str(path)
    df = pd.read_csv(path, comment="#", skipinitialspace=True)
    df.columns = [c.strip() for c in df.columns]
    cols = set(df.columns)
    missing = sorted({"dof", "rao", "unit"} - cols)
    if missing:
        _fail(p, f"missing column(s) {missing}; an RAO table needs period_s or omega_rad_s, dof, rao, unit")
    if not ({"period_s", "omega_rad_s"} & cols):
        _fail(p, "missing column period_s (or omega_rad_s)")
    if df.empty:
        _fail(p, "holds no rows")
    if "period_s" in cols:
        per = pd.to_numeric(df["period_s"], errors="coerce").to_numpy(float)
        bad = ~(per > 0)
        if bad.any():
            _fail(p, f"period_s must be positive and numeric; row(s) {(np.flatnonzero(bad) + 2).tolist()} "
                     f"hold {df['period_s'][bad].tolist()}")
        omega = 2.0 * math.pi / per
        if "omega_rad_s" in cols:
            w = pd.to_numeric(df["omega_rad_s"], errors="coerce").to_numpy(float)
            if not np.allclose(w, omega, rtol=1e-3):
                _fail(p, "period_s and omega_rad_s disagree (ω = 2π/T)")
    else:
        omega = pd.to_numeric(df["omega_rad_s"], errors="coerce").to_numpy(float)
        bad = ~(omega > 0)
        if bad.any():
            _fail(p, f"omega_rad_s must be positive; row(s) {(np.flatnonzero(bad) + 2).tolist()}")
    dofs = df["dof"].astype(str).str.strip().str.lower()
    unknown = sorted(set(dofs) - set(DOF_NAMES))
    if unknown:
        _fail(p, f"unknown dof(s) {unknown}; allowed: {list(DOF_NAMES)}")
    dof = np.array([DOF_NAMES.index(d) for d in dofs])
    units = tuple(df["unit"].astype(str).str.strip())
    for i, (d, u) in enumerate(zip(dofs, units, strict=True)):
        if u not in UNITS:
            _fail(p, f"row {i + 2}: unit {u!r} unknown; allowed: {sorted(UNITS)}")
        if (d in ROTATION_DOFS) != (u != "m/m"):
            _fail(p, f"row {i + 2}: unit {u!r} does not fit dof {d!r} (rotations: deg/m or rad/m; translations: m/m)")
    amp = pd.to_numeric(df["rao"], errors="coerce").to_numpy(float)
    if not np.all(np.isfinite(amp)) or (amp < 0).any():
        _fail(p, f"rao must be finite and non-negative; row(s) {(np.flatnonzero(~(amp >= 0)) + 2).tolist()}")
    height = np.full(len(df), np.nan)
    if "wave_height_m" in cols:
        height = pd.to_numeric(df["wave_height_m"], errors="coerce").to_numpy(float)
        if not (height[np.isfinite(height)] > 0).all():
            _fail(p, "wave_height_m must be positive where given")
    key = pd.DataFrame({"w": np.round(omega, 9), "h": np.nan_to_num(height, nan=-1.0), "d": dof})
    dup = key.duplicated(keep=False).to_numpy()
    if dup.any():
        _fail(p, f"duplicated condition (period, wave height, dof) in rows {(np.flatnonzero(dup) + 2).tolist()}")
    factor = np.array([UNITS[u] for u in units])
    amp_si = amp * factor
    has_phase = np.zeros(len(df), dtype=bool)
    value = amp_si.astype(complex)
    if "phase_deg" in cols:
        ph = pd.to_numeric(df["phase_deg"], errors="coerce").to_numpy(float)
        has_phase = np.isfinite(ph)
        value = np.where(has_phase, amp_si * np.exp(1j * np.radians(np.nan_to_num(ph))), amp_si)
    if "sigma" in cols:
        sig = pd.to_numeric(df["sigma"], errors="coerce").to_numpy(float)
        if not (sig > 0).all():
            _fail(p, "sigma must be positive in every row (leave the column out to use the case's assumption)")
        sigma = sig * factor
    else:
        sigma = default_sigma(case, dof, amp_si)
    return Observations(omega, height, dof, value, has_phase, sigma, units)


HARMONICS = 3
"""Harmonics of the wave's frequency fitted together in the time-series analysis (the first is the one kept)."""


def _waves(t: np.ndarray, omega: float, n: int = HARMONICS) -> list[np.ndarray]:
    """Columns cos kωt, sin kωt for k = 1 … n (least-squares design)."""
    return [f(k * omega * t) for k in range(1, n + 1) for f in (np.cos, np.sin)]


def _harmonic(t: np.ndarray, x: np.ndarray, omega: float) -> complex:
    """Complex amplitude X of x ≈ c + Re(X e^{iωt} + X₂ e^{2iωt} + X₃ e^{3iωt}) by least squares over a cycle.

    The mean and the second and third harmonics (as many as the samples allow) are fitted beside it and dropped:
    a cycle of samples is never exactly a period long, and they would leak in. No drift is fitted here: over one
    cycle a drift column is not orthogonal to sin ωt and lets the higher harmonics in (0.78 of a second
    harmonic's amplitude, 0.52 of a third's); :func:`detrend` takes a run's drift out first.
    """
    n = max(1, min(HARMONICS, (len(t) - 1) // 2 - 1))  # a cycle of few samples fits fewer
    c = np.linalg.lstsq(np.stack([np.ones_like(t), *_waves(t, omega, n)], axis=1), x, rcond=None)[0]
    return complex(c[1] - 1j * c[2])


def harmonics(t: np.ndarray, x: np.ndarray, omega: float) -> np.ndarray:
    """Complex amplitudes X (k,) of the columns of x (m, k) ≈ drift(t) + Re(X e^{iωt}), over many cycles.

    Of a vector x, a 0-d array. The drift, a quadratic in time (a free model in a flume wanders), is fitted
    beside them and dropped.
    """
    return _fit_drift(t, x, omega)[1]


def _fit_drift(t: np.ndarray, x: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """The drift (a quadratic in time: a free DOF's slow transient bends) and the first harmonic.

    Fitted together with the second and third harmonics.
    """
    tc = (t - t.mean()) / max(float(np.ptp(t)), 1e-300)
    a = np.stack([np.ones_like(t), tc, tc**2, *_waves(t, omega)], axis=1)  # t sin 2ωt is not orthogonal to t
    c = np.linalg.lstsq(a, x, rcond=None)[0]
    return c[0] + np.multiply.outer(tc, c[1]) + np.multiply.outer(tc**2, c[2]), c[3] - 1j * c[4]


def detrend(t: np.ndarray, x: np.ndarray, omega: float) -> np.ndarray:
    """The record less its drift (a quadratic in time), fitted over the whole record beside the harmonic at ω."""
    return x - _fit_drift(t, x, omega)[0]


def _misfit(t: np.ndarray, x: np.ndarray, omega: float) -> float:
    """Residual of a mean and three harmonics of ω fitted to x (the higher ones would pull the estimate of ω)."""
    a = np.stack([np.ones_like(t), *_waves(t, omega)], axis=1)
    return float(np.linalg.lstsq(a, x, rcond=None)[1].sum())


def _wave_omega(t: np.ndarray, eta: np.ndarray) -> float:
    """The regular wave's frequency: the FFT peak, refined by least squares of its harmonics (+ mean) to η."""
    from scipy.optimize import minimize_scalar

    dt = float(np.median(np.diff(t)))
    spec = np.abs(np.fft.rfft((eta - eta.mean()) * np.hanning(len(eta))))
    f = np.fft.rfftfreq(len(eta), dt)
    k = int(np.argmax(spec[1:]) + 1)
    w0 = 2 * math.pi * f[k]
    dw = 2 * math.pi * (f[1] - f[0])
    res = minimize_scalar(lambda w: _misfit(t, eta, w), bounds=(max(w0 - dw, 1e-3), w0 + dw),
                          method="bounded", options={"xatol": 1e-7})
    return float(res.x)


def read_time_series(path: str | Path, case: CaseConfig) -> Observations:
    """First-harmonic RAOs (with phase and uncertainty) of measured regular-wave time series.

    :func:`run_raos` per run, after ``measurement.transient_s``.
    """
    p = str(path)
    df = pd.read_csv(path, comment="#", skipinitialspace=True)
    df.columns = [c.strip() for c in df.columns]
    missing = sorted({"t_s", "eta_m"} - set(df.columns))
    if missing:
        _fail(p, f"missing column(s) {missing}; a time series needs t_s, eta_m and motion columns")
    motion = {}
    for c in df.columns:
        if c in ("t_s", "eta_m", "run"):
            continue
        dof, _, unit = c.rpartition("_")
        if dof not in DOF_NAMES or unit not in ("m", "deg", "rad") or (dof in ROTATION_DOFS) == (unit == "m"):
            _fail(p, f"column {c!r} is not a motion; use <dof>_m for translations, <dof>_deg or <dof>_rad for "
                     f"rotations, dof in {list(DOF_NAMES)}")
        motion[c] = (DOF_NAMES.index(dof), unit)
    if not motion:
        _fail(p, "no motion columns (e.g. roll_deg, heave_m)")
    runs = df.groupby("run", sort=True) if "run" in df.columns else [(0, df)]
    parts = []
    for run, g in runs:
        t = g["t_s"].to_numpy(float)
        if not (np.diff(t) > 0).all():
            _fail(p, f"run {run}: t_s must increase")
        cols = {c: (dof, unit, g[c].to_numpy(float) * (math.pi / 180.0 if unit == "deg" else 1.0))
                for c, (dof, unit) in motion.items()}
        try:
            parts.append(run_raos(t, g["eta_m"].to_numpy(float), cols, case.measurement.transient_s))
        except ValueError as exc:
            _fail(p, f"run {run}: {exc}")
    return join(parts)


def run_raos(t: np.ndarray, eta: np.ndarray, motion: dict[str, tuple[int, str, np.ndarray]], transient_s: float
             ) -> Observations:
    """First-harmonic RAOs of one regular-wave run: motion ``{column: (dof, unit, values SI)}`` against ``eta``.

    The run is cut to whole wave cycles after ``transient_s``; the RAO is fitted cycle by cycle (motion harmonic
    over wave harmonic) and its mean and standard error across cycles are reported.
    """
    keep = t >= t[0] + transient_s
    t, eta = t[keep], eta[keep]
    w = _wave_omega(t, eta)
    per = 2 * math.pi / w
    n_cyc = int((t[-1] - t[0]) // per)
    if n_cyc < MIN_CYCLES:
        raise ValueError(f"{n_cyc} whole wave cycles (T = {per:.3f} s); at least {MIN_CYCLES} are needed")
    cyc = [(t >= t[0] + i * per) & (t < t[0] + (i + 1) * per) for i in range(n_cyc)]
    eta = detrend(t, eta, w)  # a drift over the run, then cycle by cycle without one (see _harmonic)
    e_cyc = np.array([_harmonic(t[m], eta[m], w) for m in cyc])
    height = 2.0 * float(np.mean(np.abs(e_cyc)))
    rows: dict[str, list] = {k: [] for k in ("dof", "value", "sigma", "unit")}
    for dof, unit, values in motion.values():
        x = detrend(t, values[keep], w)
        r = np.array([_harmonic(t[m], x[m], w) for m in cyc]) / e_cyc
        rows["dof"].append(dof)
        rows["value"].append(complex(r.mean()))
        rows["sigma"].append(max(float(np.sqrt(0.5 * (r.real.var(ddof=1) + r.imag.var(ddof=1)) / n_cyc)), 1e-12))
        rows["unit"].append("m/m" if unit == "m" else "deg/m")
    n = len(rows["dof"])
    return Observations(np.full(n, w), np.full(n, height), np.array(rows["dof"], dtype=int),
                        np.array(rows["value"], dtype=complex), np.ones(n, dtype=bool), np.array(rows["sigma"]),
                        tuple(rows["unit"]))


def join(parts: list[Observations]) -> Observations:
    """Observations one after another."""
    if len(parts) == 1:
        return parts[0]

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(o, name) for o in parts])

    return Observations(cat("omega"), cat("wave_height"), cat("dof"), cat("value"), cat("has_phase"), cat("sigma"),
                        tuple(u for o in parts for u in o.unit))


def read_measurements(paths: list[str | Path], case: CaseConfig) -> Observations:
    """Read one or more CSV files (RAO tables or time series, told apart by their columns) and join them."""
    parts = []
    for path in paths:
        if not Path(path).is_file():
            raise FileNotFoundError(f"measured data not found: {path}")
        head = pd.read_csv(path, comment="#", nrows=0, skipinitialspace=True).columns.str.strip()
        parts.append(read_time_series(path, case) if "t_s" in head else read_rao_table(path, case))
    return join(parts)


def write_rao_table(obs: Observations, path: str | Path, header: str = "") -> Path:
    """Write observations as an RAO table CSV in their own units (atomic: temporary file, then rename)."""
    path = Path(path)
    f = obs.to_si_factor()
    df = pd.DataFrame({"period_s": np.round(obs.period_s, 9), "wave_height_m": obs.wave_height,
                       "dof": [DOF_NAMES[i] for i in obs.dof], "rao": obs.amplitude / f, "unit": list(obs.unit),
                       "phase_deg": np.where(obs.has_phase, np.degrees(np.angle(obs.value)), np.nan),
                       "sigma": obs.sigma / f})

    def write(fh: IO[Any]) -> None:
        if header:
            fh.write("".join(f"# {line}\n" for line in header.splitlines()))
        df.to_csv(fh, index=False, float_format="%.8g")

    atomic_write(path, write)
    return path
