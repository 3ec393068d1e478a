"""HydroDatabase: the AUH's and the ship's hydrodynamic coefficients at any position, frequency, heading.

Loads a database file (:mod:`hydro.bem.dbfile`) and interpolates it:

- over frequency, by cubic Hermite (:func:`hydro.interp.hermite_weights`) between stored frequencies, on
  envelopes whose wave phases were removed with each stored frequency's own wavenumber and are put back with
  the wanted one;
- over position: the incident part of the AUH's load is known exactly anywhere (the AUH-alone solution
  times the incident phase e^{−ik(x cos β + y sin β)}); the ship's part is the small-body load
  (:mod:`hydro.bem.farfield`) of the ship's flow at the AUH's centre plus, beside the hull, what the multibody
  adds to it (the remainder R). The ship's flow comes from the fine flow grid over the multibody grid
  (bicubic, phases left in) or, beyond it, from the far grid (bicubic on envelopes with e^{−ikd} divided out,
  d: distance from the hull); R is interpolated by cubic Hermite over the multibody grid's x and y (after
  dividing out the phase of a scattered wave, :meth:`HydroDatabase.scatter_phase`; e^{−ikd} for the radiated
  part) and linearly over its depths;
- over depth, with the decay f(z) of a wave's potential;
- over heading: the incident part exactly (the AUH is axisymmetric), the ship's effect linearly.

Near the hull the multibody solution is used, far away the far-field small-body model
(:mod:`hydro.bem.farfield`); between ``blend.inner_m`` and ``blend.outer_m`` from the hull they are blended
with a smooth weight, so the coefficients are continuous.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from hydro.bem.bodies import AUH, Ship
from hydro.bem.coefficients import AUHCoefficients, nearest_passive
from hydro.bem.config import HydroConfig
from hydro.bem.dbfile import complex_var, full_axis, mirror_heading_map, mirrored_flow, read_database
from hydro.bem.farfield import (
    SmallBodyModel,
    depth_factor,
    outgoing_phase,
    rotate_axisymmetric,
    small_body_load,
    small_body_model,
    vertical_wavenumber,
    wave_strain,
)
from hydro.constants import DOF_NAMES, wavenumber
from hydro.conventions import incident_phase
from hydro.interp import bicubic, bracket, cubic_weights, hermite_weights, interp_axis, multilinear, smoothstep
from hydro.validation import check_range

LONG_WAVE_KR = 0.1
"""Below this kR (R: AUH radius) the small-body strain coefficient is held at its value just above."""
_WEIGHT_CACHE_MAX = 65536
"""Entries of the interpolation weights' cache (per position and axis, per heading) before it is cleared."""
_HEADING_GAP_MAX = math.radians(45.0) + 1e-9
"""Widest gap between stored headings across which the ship's effect is interpolated (rad)."""


class HydroDatabase:
    """A loaded, validated hydrodynamic database (see the module docstring)."""

    def __init__(self, path: str | Path, expect_config: HydroConfig | None = None) -> None:
        self.path = Path(path)
        self.ds, self.cfg = read_database(self.path, expect_config)
        self.auh = AUH(self.cfg.auh, self.cfg.water)
        self.ship = Ship(self.cfg.ship, self.cfg.water)
        self.omegas = self.ds["omega"].values.astype(float)
        self.headings = self.ds["heading"].values.astype(float)
        self.k = np.array([wavenumber(w, self.cfg.water.depth_m, self.cfg.water.g_m_s2) for w in self.omegas])
        self.alone_z = self.ds["alone_z"].values.astype(float)
        self.alone_omegas = self.ds["alone_omega"].values.astype(float)
        if not np.allclose(self.alone_omegas[: len(self.omegas)], self.omegas):
            raise ValueError(f"{self.path}: alone_omega does not start with the database's omega axis")
        self._alone_cache: dict[tuple[int, float], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._sb_cache: dict[tuple[int, float], SmallBodyModel] = {}
        self._weight_cache: dict[tuple, Any] = {}  # see _memo
        self.near_axes = [self.ds[a].values.astype(float) for a in ("near_x", "near_y", "near_z")]
        self._heading_map = mirror_heading_map(self.headings)
        self.far_axes = [self.ds["far_x"].values.astype(float), full_axis(self.ds["far_y"].values.astype(float))[0]]
        b = self.cfg.blend
        nx, ny = self.near_axes[0], self.near_axes[1]
        lim_x, lim_y = 0.5 * self.cfg.ship.length_m + b.outer_m, 0.5 * self.cfg.ship.beam_m + b.outer_m
        if nx[0] > -lim_x + 1e-6 or nx[-1] < lim_x - 1e-6 or ny[0] > -lim_y + 1e-6 or ny[-1] < lim_y - 1e-6:
            raise ValueError(f"{self.path}: the near grid x [{nx[0]}, {nx[-1]}] m, y [{ny[0]}, {ny[-1]}] m must "
                             f"cover the blend zone |x| ≤ {lim_x} m, |y| ≤ {lim_y} m")

    # ------------------------------------------------------------------------------------ validation
    def check_omega(self, omega: float) -> float:
        """Return ``omega`` (rad/s) or raise ``ValueError`` if outside the stored frequencies."""
        return check_range("omega (rad/s)", omega, float(self.omegas[0]), float(self.omegas[-1]))

    def check_band(self, omegas: np.ndarray) -> None:
        """Raise ``ValueError`` unless all of a sea's component frequencies (rad/s) lie in the stored band."""
        lo, hi = float(np.min(omegas)), float(np.max(omegas))
        if lo < self.omegas[0] or hi > self.omegas[-1]:
            raise ValueError(f"sea components span {lo:.3f}–{hi:.3f} rad/s; the database holds "
                             f"[{self.omegas[0]:g}, {self.omegas[-1]:g}] rad/s: synthesise within that band")

    def check_heading(self, heading: float) -> float:
        """Return the heading (rad) in [0, 2π) or raise ``ValueError`` if the database cannot give it."""
        h = float(np.mod(float(heading), 2 * np.pi))
        diffs = np.abs(np.angle(np.exp(1j * (self.headings - h))))
        if diffs.min() < 1e-6:
            return h
        j0, j1, _ = self.heading_bracket(h)
        gap = float(np.mod(self.headings[j1] - self.headings[j0], 2 * np.pi))
        if gap > _HEADING_GAP_MAX:
            raise ValueError(f"heading = {math.degrees(h):.2f}° lies between stored headings "
                             f"{math.degrees(self.headings[j0]):.1f}° and {math.degrees(self.headings[j1]):.1f}° "
                             f"more than 45° apart; allowed: the stored headings "
                             f"{np.round(np.degrees(self.headings), 1).tolist()} or between neighbours ≤ 45° apart")
        return h

    def check_position(self, pos_s: Sequence[float] | np.ndarray) -> np.ndarray:
        """Return the position (m, ship frame) or raise ``ValueError`` (outside the area, in the hull, dry)."""
        p = np.asarray(pos_s, dtype=float).reshape(3)
        self.auh.check_position(p, self.ship)
        fx, fy = self.far_axes
        check_range("position x (m)", p[0], float(fx[0]), float(fx[-1]))
        check_range("position y (m)", p[1], float(fy[0]), float(fy[-1]))
        check_range("position z (m)", p[2], float(self.alone_z[0]), float(self.alone_z[-1]))
        return p

    def heading_bracket(self, h: float) -> tuple[int, int, float]:
        """Indices of the stored headings on either side of ``h`` (rad) and the weight of the second."""
        # kept per stored heading set and heading
        return self._memo(("heading", self.headings.tobytes(), float(h)), lambda: self._heading_bracket(float(h)))

    def _memo(self, key: tuple, make: Callable[[], Any]) -> Any:
        """The value kept under ``key`` in the weights' cache, made by ``make()`` on a miss.

        The cache holds at most :data:`_WEIGHT_CACHE_MAX` entries (cleared when full).
        """
        cache = self.__dict__.setdefault("_weight_cache", {})
        hit = cache.get(key)
        if hit is None:
            if len(cache) > _WEIGHT_CACHE_MAX:
                cache.clear()
            hit = cache[key] = make()
        return hit

    def _heading_bracket(self, h: float) -> tuple[int, int, float]:
        order = np.argsort(self.headings)
        hs = self.headings[order]
        ext = np.concatenate([hs, [hs[0] + 2 * np.pi]])
        h = float(hs[0] + np.mod(h - hs[0], 2 * np.pi))  # into [hs[0], hs[0] + 2π)
        i = int(np.clip(np.searchsorted(ext, h, side="right") - 1, 0, len(hs) - 1))
        t = (h - ext[i]) / (ext[i + 1] - ext[i])
        return int(order[i]), int(order[(i + 1) % len(hs)]), float(t)

    def at_heading(self, values: np.ndarray, h: float, axis: int = 0) -> np.ndarray:
        """``values`` given per stored heading along ``axis``, linear between the stored headings around ``h`` (rad)."""
        j0, j1, th = self.heading_bracket(h)
        v = np.moveaxis(np.asarray(values), axis, 0)
        return (1 - th) * v[j0] + th * v[j1]

    def _axis_weights(self, axis: str, value: float) -> tuple:
        """Interpolation weights on one of the database's horizontal axes at ``value`` (m), kept per position.

        ``axis``: ``near_x``, ``near_y`` (:func:`hermite_weights`), ``flow_x``, ``flow_y``, ``far_x``, ``far_y``
        (:func:`cubic_weights`), ``near_z`` (:func:`bracket`). The table asks for one position at every stored
        frequency, so the weights are computed once per position, not once per frequency.
        """
        return self._memo((axis, value), lambda: self._make_axis_weights(axis, value))

    def _make_axis_weights(self, axis: str, value: float) -> tuple:
        grid, i = axis.split("_")
        j = "xyz".index(i)
        if grid == "near":
            ax = self.near_axes[j]
            hit = bracket(ax, value) if i == "z" else hermite_weights(ax, value)
        else:
            hit = cubic_weights((self._flow_axes if grid == "flow" else self.far_axes)[j], value)
        for arr in hit if isinstance(hit[0], np.ndarray) else ():
            arr.flags.writeable = False  # shared by every later query at this position
        return hit

    # --------------------------------------------------------------------------------------- envelopes
    @cached_property
    def _alone(self) -> dict[str, np.ndarray]:
        ds, nw = self.ds, len(self.omegas)  # the AUH-alone axis starts with the database's band
        x0 = (complex_var(ds, "alone_froude_krylov") + complex_var(ds, "alone_diffraction"))[:, :nw]  # (z, ω, 6)
        f = np.stack([depth_factor(k, self.alone_z, self.cfg.water.depth_m) for k in self.k], axis=1)
        return {"x0_env": x0 / f[..., None], "A": ds["alone_added_mass"].values[:, :nw].astype(float),
                "B": ds["alone_radiation_damping"].values[:, :nw].astype(float)}

    @cached_property
    def _increment_alone(self) -> dict[str, np.ndarray]:
        """The AUH alone on the multibody's AUH mesh, every depth and frequency (the small-body model's calibration).

        The envelope of its heading-0 excitation (depth decay divided out) and its added mass.
        """
        ds = self.ds
        x0 = complex_var(ds, "increment_alone_froude_krylov") + complex_var(ds, "increment_alone_diffraction")
        f = np.stack([depth_factor(k, self.alone_z, self.cfg.water.depth_m) for k in self.k], axis=1)
        return {"x0_env": x0 / f[..., None], "A": ds["increment_alone_added_mass"].values.astype(float)}

    def alone_radiation(self, z: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The AUH alone's radiation at CG depth z (m) over its whole solved band, and its solved A∞.

        Returns ``(omegas (n,) rad/s, added_mass (n, 6, 6), damping (n, 6, 6), added_mass_inf (6, 6))``, linear
        in depth between the stored depths: the data of a radiation-memory fit (to ≥ 8 rad/s, past the damping's
        peak even just under the surface).
        """
        check_range("z (m)", z, float(self.alone_z[0]), float(self.alone_z[-1]))
        br = [bracket(self.alone_z, z)]
        ds = self.ds
        return (self.alone_omegas, multilinear(ds["alone_added_mass"].values.astype(float), br),
                multilinear(ds["alone_radiation_damping"].values.astype(float), br),
                multilinear(ds["alone_added_mass_inf"].values.astype(float), br))

    def scatter_phase(self, k: float, heading: np.ndarray | float, x_s: np.ndarray | float, y_s: np.ndarray | float
                      ) -> np.ndarray:
        """Phase of a wave the hull scatters: the incident phase at the nearest hull point, then e^{−ikd}.

        Beside the hull the scattered wave stays locked to the incident one along the side, and away from it
        it travels outward; dividing the ship-induced load by this phase leaves an envelope that varies
        slowly along x, y and heading (removing e^{−ikd} alone left it aliased along the sides).
        """
        half_l, half_b = 0.5 * self.cfg.ship.length_m, 0.5 * self.cfg.ship.beam_m
        xh, yh = np.clip(x_s, -half_l, half_l), np.clip(y_s, -half_b, half_b)
        return incident_phase(k, heading, xh, yh) * outgoing_phase(k, self.ship.horizontal_distance(x_s, y_s))

    def alone_coefficients(self, iw: int, z: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """AUH-alone (A, B, heading-0 excitation with phase at its CG) at stored frequency index ``iw``, depth z."""
        return self._alone_at(iw, z)

    def _alone_at(self, iw: int, z: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """AUH-alone A, B and heading-0 excitation (phase at its CG) at stored frequency ``iw``, depth z."""
        key = (iw, float(z))
        hit = self._alone_cache.get(key)
        if hit is not None:
            return hit
        br = [bracket(self.alone_z, z)]
        al = self._alone
        f = float(depth_factor(self.k[iw], z, self.cfg.water.depth_m))
        out = (multilinear(al["A"][:, iw], br), multilinear(al["B"][:, iw], br),
               multilinear(al["x0_env"][:, iw], br) * f)
        if len(self._alone_cache) > 4096:
            self._alone_cache.clear()
        self._alone_cache[key] = out
        return out

    @cached_property
    def _near(self) -> dict[str, np.ndarray]:
        """Near-grid envelopes on the database's ω axis, phases removed.

        The ship's increment to the AUH's coefficients, and what the multibody adds to the small-body load of the
        ship's flow (scattered and radiated). The multibody is solved at every ``near_grid.frequency_stride``-th
        frequency; in between its envelopes are interpolated linearly in ω (the small-body part, from the fine flow
        grid, is at every frequency).
        """
        ds = self.ds
        xg, yg, zg = self.near_axes
        X, Y = np.meshgrid(xg, yg, indexing="ij")
        d = self.ship.horizontal_distance(X, Y)  # (x, y)
        exc = complex_var(ds, "near_froude_krylov") + complex_var(ds, "near_diffraction")  # (x,y,z,ω_near,h,6)
        A = ds["near_added_mass"].values.astype(float)
        B = ds["near_radiation_damping"].values.astype(float)
        Ac = ds["near_coupling_added_mass"].values.astype(float)
        Bc = ds["near_coupling_damping"].values.astype(float)
        res = np.empty_like(exc)
        dA, dB = np.empty_like(A), np.empty_like(B)
        cpl = np.empty(Ac.shape, dtype=complex)
        # The ship's increment: multibody minus the AUH alone on the same (multibody) AUH mesh, so that mesh
        # errors of the AUH's own coefficients cancel; the fine AUH-alone solution is added back on use.
        a_ref = ds["near_alone_added_mass"].values.astype(float)  # (z, ω_near, 6, 6)
        b_ref = ds["near_alone_radiation_damping"].values.astype(float)
        x_ref = complex_var(ds, "near_alone_froude_krylov") + complex_var(ds, "near_alone_diffraction")
        near_iw = [int(np.argmin(np.abs(self.omegas - w))) for w in ds["near_omega"].values]
        for jn, iw in enumerate(near_iw):
            w, k = float(self.omegas[iw]), float(self.k[iw])
            back = 1.0 / outgoing_phase(k, d)[:, :, None]
            sback = [1.0 / self.scatter_phase(k, h, X, Y)[..., None] for h in self.headings]
            for iz, z in enumerate(zg):
                f = float(depth_factor(k, z, self.cfg.water.depth_m))
                dA[:, :, iz, jn] = A[:, :, iz, jn] - a_ref[iz, jn]
                dB[:, :, iz, jn] = B[:, :, iz, jn] - b_ref[iz, jn]
                for ih, h in enumerate(self.headings):
                    inc = rotate_axisymmetric(x_ref[iz, jn], h)[None, None, :] * incident_phase(k, h, X, Y)[..., None]
                    res[:, :, iz, jn, ih] = (exc[:, :, iz, jn, ih] - inc) * sback[ih] / f
                cpl[:, :, iz, jn] = (w * w * Ac[:, :, iz, jn] - 1j * w * Bc[:, :, iz, jn]) * back[..., None] / f
                # what the small-body model makes of the ship's flow there is carried by the fine flow grid; the
                # multibody grid keeps only the rest (the AUH's own interaction with the hull, finite-size terms)
                for i, x in enumerate(xg):
                    for j, y in enumerate(yg):
                        sca, rad = self._flow_loads(iw, float(x), float(y), iz)
                        res[i, j, iz, jn] -= sca
                        cpl[i, j, iz, jn] -= rad
        wn = ds["near_omega"].values.astype(float)
        return {name: interp_axis(arr, wn, self.omegas, axis=3) for name, arr in
                (("residual_env", res), ("dA", dA), ("dB", dB), ("coupling_env", cpl))}

    @cached_property
    def _far(self) -> dict[str, np.ndarray]:
        """Far-grid envelopes: the ship's scattered and radiated flow with the outgoing phase removed."""
        ds = self.ds
        X, Y = np.meshgrid(*self.far_axes, indexing="ij")
        d = self.ship.horizontal_distance(X, Y)
        # Out here the scattered waves spread from the whole hull, and e^{−ikd} alone leaves the smoother
        # envelope (median midpoint error 4.6 % against 7.6 % with the near grid's side-locked phase at 3 rad/s).
        back = 1.0 / np.stack([outgoing_phase(k, d) for k in self.k], axis=-1)[..., None, None]  # (x, y, ω, 1, 1)
        y_half = ds["far_y"].values.astype(float)
        return {name: mirrored_flow(complex_var(ds, f"far_{name}"), y_half, name, self._heading_map)[0] * back
                for name in ("scattered_velocity", "radiated_velocity")}

    @cached_property
    def _flow(self) -> dict[str, np.ndarray]:
        """Fine-grid values of the ship's flow over the multibody grid (full y), each depth level's decay divided out.

        The phases are left in: at 0.5 m the grid holds ≥ 10 points per wave up to 3.5 rad/s, and dividing out the
        scattered wave's phase (:meth:`scatter_phase`), whose gradient jumps at the hull's sides, put a kink into
        the values that the bicubic then spread (up to 13 % of the ship's part of the load just under the bilge at
        3.4 rad/s, against 1 % with the phases left in).
        """
        ds = self.ds
        y_half = ds["flow_y"].values.astype(float)
        flow = {name: mirrored_flow(complex_var(ds, f"near_flow_{name}"), y_half, name, self._heading_map)
                for name in ("scattered_velocity", "scattered_strain", "radiated_velocity", "radiated_strain")}
        zg = self.near_axes[2]
        out = {k: v[0].copy() for k, v in flow.items()}  # (x, y, z, ω, h or ship dof, component)
        for iw, k in enumerate(self.k):
            f = depth_factor(k, zg, self.cfg.water.depth_m)[None, None, :, None, None]
            for name in out:
                out[name][:, :, :, iw] = out[name][:, :, :, iw] / f
        return out

    @cached_property
    def _flow_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The fine flow grid's x and (full, mirrored) y axes, m."""
        return self.ds["flow_x"].values.astype(float), full_axis(self.ds["flow_y"].values.astype(float))[0]

    def _flow_loads(self, iw: int, x: float, y: float, iz: int, phase: str = "near"
                    ) -> tuple[np.ndarray, np.ndarray]:
        """Small-body loads of the ship's flow (fine grid, bicubic) at (x, y) on depth level ``iz``.

        Returns the scattered-wave load per heading (h, 6) and the coupling per ship DOF (6 AUH, 6 ship), both as
        envelopes: the level's decay divided out, and the phases as the near model holds them (``phase="near"``:
        the scattered wave's, :meth:`scatter_phase`, and e^{−ikd} for the radiated) or as the far model does
        (``"far"``: e^{−ikd} for both).
        """
        fl = self._flow
        cx, cy = self._axis_weights("flow_x", float(x)), self._axis_weights("flow_y", float(y))
        sb = self._small_body(iw, float(self.near_axes[2][iz]))
        w = float(self.omegas[iw])
        k = float(self.k[iw])
        sca = small_body_load(sb, w, bicubic(fl["scattered_velocity"][:, :, iz, iw], cx, cy),
                              bicubic(fl["scattered_strain"][:, :, iz, iw], cx, cy))
        rad = small_body_load(sb, w, bicubic(fl["radiated_velocity"][:, :, iz, iw], cx, cy),
                              bicubic(fl["radiated_strain"][:, :, iz, iw], cx, cy))
        out = complex(outgoing_phase(k, float(self.ship.horizontal_distance(x, y))))
        sca = sca / (self.scatter_phase(k, self.headings, x, y)[:, None] if phase == "near" else out)
        return sca, rad.T / out

    def _flow_loads_at(self, iw: int, p: np.ndarray, phase: str) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_flow_loads` at the AUH's position ``p``, linear between the flow grid's depth levels.

        The wave's decay f(z) is put back (with one level, that alone carries the load to z).
        """
        z0, z1, tz = self._axis_weights("near_z", float(p[2]))
        lo = self._flow_loads(iw, float(p[0]), float(p[1]), z0, phase)
        hi = lo if z1 == z0 else self._flow_loads(iw, float(p[0]), float(p[1]), z1, phase)
        f = float(depth_factor(self.k[iw], p[2], self.cfg.water.depth_m))
        return ((1 - tz) * lo[0] + tz * hi[0]) * f, ((1 - tz) * lo[1] + tz * hi[1]) * f

    def _small_body(self, iw: int, z: float) -> SmallBodyModel:
        """Small-body model at stored frequency ``iw`` and depth z, calibrated on the multibody's AUH mesh.

        The ship's increment (multibody minus the AUH alone) is defined on that mesh; calibrated on the fine mesh
        instead, the model would carry the two meshes' difference in the AUH's own excitation (3 % in heave at
        3.4 rad/s) into the ship's part of the load, where the ship's waves cancel the incident one (the lee side,
        the nodes of standing waves) as a tenfold larger share of the total.

        Its strain coefficient β divides by φ_xz ∝ k, so in long waves (kR below
        :data:`LONG_WAVE_KR`) it is taken from the first frequency above, where it is well conditioned
        (the strain term itself vanishes with k there).
        """
        key = (iw, float(z))
        hit = self._sb_cache.get(key)
        if hit is not None:
            return hit
        br = [bracket(self.alone_z, z)]
        inc = self._increment_alone
        a_al = multilinear(inc["A"][:, iw], br)
        x0 = multilinear(inc["x0_env"][:, iw], br) * float(depth_factor(self.k[iw], z, self.cfg.water.depth_m))
        w = self.cfg.water
        sb = small_body_model(x0, a_al, w.rho_kg_m3 * self.auh.volume, self.auh.bg, float(self.omegas[iw]),
                              float(self.k[iw]), z, w.g_m_s2, w.depth_m)
        ok = np.nonzero(self.k * self.auh.radius >= LONG_WAVE_KR)[0]
        if self.k[iw] * self.auh.radius < LONG_WAVE_KR and len(ok):
            sb = sb._replace(beta=self._small_body(int(ok[0]), z).beta)
        if len(self._sb_cache) > 4096:
            self._sb_cache.clear()
        self._sb_cache[key] = sb
        return sb

    # ---------------------------------------------------------------------------------------- models
    def ship_wave_velocity(self, iw: int, pos_s: np.ndarray, heading: float, ship_xi: np.ndarray) -> np.ndarray:
        """Velocity (3,) at ``pos_s`` of the waves the ship scatters and radiates (moving by ``ship_xi``, (6,)).

        Per m of incident wave amplitude at stored frequency index ``iw``, phase at the ship frame's origin; from
        the far grid (beyond the multibody grid's reach), carried to the AUH's depth by the waves' decay.
        """
        p = np.asarray(pos_s, dtype=float)
        k = float(self.k[iw])
        fr = self._far
        cx, cy = cubic_weights(self.far_axes[0], p[0]), cubic_weights(self.far_axes[1], p[1])
        scale = float(depth_factor(k, p[2], self.cfg.water.depth_m)
                      / depth_factor(k, self.cfg.far_grid.z_m, self.cfg.water.depth_m))
        sca = bicubic(fr["scattered_velocity"][:, :, iw], cx, cy)  # (h, 3)
        rad = bicubic(fr["radiated_velocity"][:, :, iw], cx, cy)  # (ship dof, 3)
        env = self.at_heading(sca, float(np.mod(heading, 2 * np.pi))) + np.asarray(ship_xi, dtype=complex) @ rad
        return np.asarray(env * scale * outgoing_phase(k, float(self.ship.horizontal_distance(p[0], p[1]))))

    def _in_flow_grid(self, x_s: float, y_s: float) -> bool:
        """Whether (x, y) (m, ship frame) lies inside the fine flow grid (which covers the blend zone)."""
        fx, fy = self._flow_axes
        return bool(fx[0] <= x_s <= fx[-1] and fy[0] <= y_s <= fy[-1])

    def blend_weight(self, x_s: float, y_s: float) -> float:
        """Weight of the multibody (near) model at (x, y): 1 up to ``inner_m`` from the hull, 0 past ``outer_m``."""
        b = self.cfg.blend
        d = float(self.ship.horizontal_distance(x_s, y_s))
        return float(1.0 - smoothstep((d - b.inner_m) / (b.outer_m - b.inner_m)))

    def envelopes(self, model: str, iw: int, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, ship-induced excitation envelope per stored heading (h, 6), coupling envelope) of one model.

        ``model`` is ``near`` or ``far``; ``iw`` a stored frequency index; ``p`` a checked position (m, ship frame).
        The excitation envelope is relative to the near model's scattered phase (:meth:`scatter_phase`) or, far, to
        e^{−ikd}; the coupling envelope (6 AUH, 6 ship) to e^{−ikd}. A heading between the stored ones is linear
        between its two neighbours (:meth:`at_heading`), as :meth:`coefficients` takes it; everything else
        here is the same for every heading, so a caller wanting many headings asks once.
        """
        a_al, b_al, x0 = self._alone_at(iw, p[2])
        k = self.k[iw]
        if model == "near":
            nr = self._near
            xg, yg, zg = self.near_axes
            cx, cy = self._axis_weights("near_x", float(p[0])), self._axis_weights("near_y", float(p[1]))
            bz = [self._axis_weights("near_z", float(p[2]))]
            f = float(depth_factor(k, p[2], self.cfg.water.depth_m))
            sca, rad = self._flow_loads_at(iw, p, "near")

            def at(name: str) -> np.ndarray:  # cubic Hermite over x and y, linear over z
                return multilinear(bicubic(nr[name][:, :, :, iw], cx, cy), bz)

            return a_al + at("dA"), b_al + at("dB"), at("residual_env") * f + sca, at("coupling_env") * f + rad
        # The ship's flow: from the fine flow grid up to the blend zone's inner edge, from the far grid past its outer
        # edge (where the flow grid ends), the two blended across it with the near model's weight.
        w_flow = self.blend_weight(float(p[0]), float(p[1])) if self._in_flow_grid(p[0], p[1]) else 0.0
        if w_flow == 1.0:
            sca, rad = self._flow_loads_at(iw, p, "far")
            return a_al, b_al, sca, rad
        fr = self._far
        cx, cy = self._axis_weights("far_x", float(p[0])), self._axis_weights("far_y", float(p[1]))
        scale = float(depth_factor(k, p[2], self.cfg.water.depth_m)
                      / depth_factor(k, self.cfg.far_grid.z_m, self.cfg.water.depth_m))
        sb = self._small_body(iw, p[2])
        w = float(self.omegas[iw])
        kv = vertical_wavenumber(k, p[2], self.cfg.water.depth_m)
        u_sca = bicubic(fr["scattered_velocity"][:, :, iw], cx, cy) * scale
        u_rad = bicubic(fr["radiated_velocity"][:, :, iw], cx, cy) * scale
        sca = small_body_load(sb, w, u_sca, wave_strain(u_sca, kv))  # (h, 6)
        rad = small_body_load(sb, w, u_rad, wave_strain(u_rad, kv)).T  # (6 AUH, 6 ship)
        if w_flow > 0.0:
            sca_f, rad_f = self._flow_loads_at(iw, p, "far")
            sca, rad = w_flow * sca_f + (1.0 - w_flow) * sca, w_flow * rad_f + (1.0 - w_flow) * rad
        return a_al, b_al, sca, rad

    def _envelopes(self, model: str, iw: int, p: np.ndarray, h: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`envelopes` with the excitation envelope at heading ``h`` (6,)."""
        a, b, exc, cpl = self.envelopes(model, iw, p)
        return a, b, self.at_heading(exc, h), cpl

    def materialise(self) -> None:
        """Build the lazily derived grids (near and far envelopes, the fine flow grid) now.

        Call it before forking worker processes: each would otherwise build them again for itself (5–10 s each).
        """
        _ = self._near, self._far, self._flow

    def check_query(self, pos_s: Sequence[float] | np.ndarray, omega: float, heading: float, model: str
                    ) -> tuple[np.ndarray, float, float, float]:
        """Checked (position, ω, heading in [0, 2π)) of a query, and the weight of the near model for ``model``.

        ``model`` is one of ``blend``, ``near`` (then the position must lie on the multibody grid), ``far`` and
        ``alone``; anything else, or a position, frequency or heading outside the database, is a ValueError.
        """
        if model not in ("blend", "near", "far", "alone"):
            raise ValueError(f"model = {model!r}; allowed: 'blend', 'near', 'far', 'alone'")
        p = self.check_position(pos_s)
        omega = self.check_omega(omega)
        h = self.check_heading(heading)
        if model == "near":
            xg, yg, _ = self.near_axes
            check_range("position x (m) for the near model", p[0], float(xg[0]), float(xg[-1]))
            check_range("position y (m) for the near model", p[1], float(yg[0]), float(yg[-1]))
        w_near = {"near": 1.0, "far": 0.0, "alone": 0.0, "blend": self.blend_weight(p[0], p[1])}[model]
        return p, omega, h, w_near

    def coefficients(self, pos_s: Sequence[float] | np.ndarray, omega: float, heading: float,
                     model: str = "blend") -> AUHCoefficients:
        """The AUH's coefficients beside the ship.

        Parameters
        ----------
        pos_s : array_like, shape (3,)
            AUH CG in the ship frame, m.
        omega : float
            Wave angular frequency, rad/s.
        heading : float
            Wave heading, rad.
        model : {"blend", "near", "far", "alone"}
            ``blend`` (default) hands over from the multibody to the far-field model with distance;
            ``near`` and ``far`` force one of them (for comparisons); ``alone`` ignores the ship.
        """
        p, omega, h, w_near = self.check_query(pos_s, omega, heading, model)
        k = wavenumber(omega, self.cfg.water.depth_m, self.cfg.water.g_m_s2)
        a, b = np.zeros((6, 6)), np.zeros((6, 6))
        r = {"near": np.zeros(6, dtype=complex), "far": np.zeros(6, dtype=complex)}
        c, x0 = np.zeros((6, 6), dtype=complex), np.zeros(6, dtype=complex)
        d = float(self.ship.horizontal_distance(p[0], p[1]))
        for iw, w_omega in self._omega_weights(omega):
            if model == "alone":
                a_al, b_al, _ = self._alone_at(iw, p[2])
                a, b = a + w_omega * a_al, b + w_omega * b_al
            for m, wgt in (() if model == "alone" else (("near", w_near), ("far", 1.0 - w_near))):
                if wgt > 0.0:
                    ea, eb, er, ec = self._envelopes(m, iw, p, h)
                    a, b = a + w_omega * wgt * ea, b + w_omega * wgt * eb
                    r[m], c = r[m] + w_omega * wgt * er, c + w_omega * wgt * ec
            x0 = x0 + w_omega * self._alone_at(iw, p[2])[2]
        b = nearest_passive(b)
        out = complex(outgoing_phase(k, d))
        ship_part = r["near"] * complex(self.scatter_phase(k, h, p[0], p[1])) + r["far"] * out
        exc = rotate_axisymmetric(x0, h) * complex(incident_phase(k, h, p[0], p[1])) + ship_part
        return AUHCoefficients(a, b, exc, c * out)

    def _omega_weights(self, omega: float) -> list[tuple[int, float]]:
        """Stored frequencies and their weights for ``omega``: cubic Hermite (:func:`hydro.interp.hermite_weights`).

        The ship's part of the load is interpolated as an envelope, its wave phase at each stored frequency
        divided out; what is left still turns with ω where the ship's waves come from a stretch of hull (a far
        point off its end sees the stern and the bow at paths up to its length apart), by up to ~1 rad between
        stored frequencies at 3.5 rad/s. Linearly, half-way, that errs by 1 − cos(½ Δφ) (12 % at 1 rad), cubically
        by an order less; at the stored frequencies both are exact.
        """
        idx, wts = hermite_weights(self.omegas, omega)  # distinct nodes; its padding weighs zero
        return [(int(i), float(wt)) for i, wt in zip(idx, wts, strict=True) if wt != 0.0]

    def ship_coefficients(self, omega: float, heading: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ship (6 × 6 added mass, 6 × 6 damping, (6,) complex excitation, phase at the origin)."""
        omega = self.check_omega(omega)
        h = self.check_heading(heading)
        ds = self.ds
        A = ds["ship_added_mass"].values.astype(float)
        B = ds["ship_radiation_damping"].values.astype(float)
        X = complex_var(ds, "ship_froude_krylov") + complex_var(ds, "ship_diffraction")
        Xh = self.at_heading(X, h, axis=1)
        wts = self._omega_weights(omega)  # cubic, as the AUH's: the ship's heave and pitch resonate in the band
        a = np.asarray(sum(wt * A[i] for i, wt in wts))
        b = nearest_passive(np.asarray(sum(wt * B[i] for i, wt in wts)))  # a cubic can dip where B is ~0
        return a, b, np.asarray(sum(wt * Xh[i] for i, wt in wts))

    @staticmethod
    def dof_index(dof: str) -> int:
        """Index of a DOF name, or ``ValueError`` listing the allowed names."""
        if dof not in DOF_NAMES:
            raise ValueError(f"dof = {dof!r} is not a DOF name; allowed: {list(DOF_NAMES)}")
        return DOF_NAMES.index(dof)
