"""The AUH's mean drift loads anywhere around the ship: the database's drift forms, interpolated, and their use.

Three models, as for the first-order loads (:mod:`hydro.bem.database`), blended by distance from the hull:

- **alone**: the AUH alone's form (fine mesh) at heading 0, turned to the wave's heading (a body of revolution);
  over depth the wave–wave block is interpolated on f(z)², the wave–motion block on f(z), f the wave's decay.
- **near** (the multibody grid): the alone form plus the ship's increment, the multibody form minus the AUH
  alone on the multibody's own AUH mesh (so that the coarse mesh's own error cancels), interpolated
  multilinearly over position and linearly over heading. The ship moves on its RAO (built in).
- **far**: the AUH alone in the waves the ship scatters and radiates. Locally the ship's wave is taken as one
  plane wave travelling away from the nearest point of the hull, with the amplitude that fits its velocity
  (:meth:`HydroDatabase.ship_wave_velocity`) best; the AUH-alone form for two waves — stored for every relative
  heading Δ = m·2π/n_azimuth and interpolated trigonometrically between them — then gives the mean load of
  the incident wave, of the ship's wave and of the two together (the standing-wave pattern of the weather side).

Everything in earth axes about the AUH's mean CG, per m² of wave amplitude, motions relative to the incident wave
at the CG (:class:`hydro.bem.drift.DriftQTF`); :func:`auh_drift` turns a form and a motion RAO into loads, in earth
and body axes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cached_property
from typing import NamedTuple

import numpy as np

from hydro.bem.database import HydroDatabase
from hydro.bem.dbfile import complex_var, mirror_heading_map, mirrored_drift
from hydro.bem.drift import MOTIONS, DriftQTF, body_axes, rotate_qtf, rotation_about_z
from hydro.bem.farfield import depth_factor, plane_wave_kinematics
from hydro.constants import wavenumber
from hydro.conventions import incident_phase
from hydro.freq.rao import ExtraDamping, auh_rao, ship_rao
from hydro.interp import bracket, interp_axis, multilinear


def periodic_interp(values: np.ndarray, delta: float) -> np.ndarray:
    """Trigonometric interpolation at angle ``delta`` (rad) of samples (N, …) at 2πm/N, m = 0 … N − 1.

    Exact for any trigonometric polynomial of degree < N/2 (the Nyquist term of an even N is split evenly).
    """
    v = np.asarray(values)
    n = v.shape[0]
    c = np.fft.fft(v, axis=0) / n
    freq = np.fft.fftfreq(n, d=1.0 / n)
    phase = np.exp(1j * freq * delta)
    if n % 2 == 0:  # the Nyquist coefficient stands for cos(NΔ/2): half at +N/2, half at −N/2
        phase[n // 2] = math.cos(0.5 * n * delta)
    out = np.tensordot(phase, c, axes=(0, 0))
    return out if np.iscomplexobj(v) else np.real(out)


def travel_direction(velocity: np.ndarray) -> float:
    """Heading (rad) a wave of velocity amplitude (3,) travels toward: the principal axis of its horizontal velocity.

    For a plane wave toward θ (our convention) u_h = −i u_z (cos θ, sin θ); the axis e maximises |u_h·e|, its
    sign makes Re((u_h·e) conj(−i u_z)) positive.
    """
    u = np.asarray(velocity, dtype=complex)
    vals, vecs = np.linalg.eigh(np.real(np.outer(u[:2], np.conj(u[:2]))))
    e = vecs[:, -1]
    if np.real((u[:2] @ e) * np.conj(-1j * u[2])) < 0.0:
        e = -e
    return math.atan2(float(e[1]), float(e[0]))


class DriftModel:
    """Mean-drift forms of a loaded database (see the module docstring)."""

    def __init__(self, db: HydroDatabase) -> None:
        self.db = db
        ds = db.ds
        if "alone_drift_ww_re" not in ds:
            raise ValueError(f"{db.path} holds no drift forms (schema {ds.attrs.get('schema_version')}); "
                             "rebuild it with `auh hydro build`")
        self._alone_ww = complex_var(ds, "alone_drift_ww")  # (z, ω, Δ, 6)
        self._alone_wr = complex_var(ds, "alone_drift_wr")  # (z, ω, 6, 5)
        self._alone_rr = complex_var(ds, "alone_drift_rr")  # (z, ω, 6, 5, 5)

    # -------------------------------------------------------------------------------------------- alone
    def _depth_factors(self, iw: int, z: np.ndarray | float) -> np.ndarray:
        return np.asarray(depth_factor(float(self.db.k[iw]), z, self.db.cfg.water.depth_m))

    def alone_pair(self, iw: int, z: float) -> tuple[np.ndarray, DriftQTF]:
        """The AUH alone at stored frequency ``iw`` and depth z (m): its two-wave block (Δ, 6) and heading-0 form."""
        fz = self._depth_factors(iw, self.db.alone_z)
        br = [bracket(self.db.alone_z, z)]
        f = float(self._depth_factors(iw, z))
        pair = multilinear(self._alone_ww[:, iw] / (fz**2)[:, None, None], br) * f * f
        wr = multilinear(self._alone_wr[:, iw] / fz[:, None, None], br) * f
        rr = multilinear(self._alone_rr[:, iw], br)
        return pair, DriftQTF(np.real(pair[0]), wr, rr)

    def alone(self, iw: int, z: float, heading: float) -> DriftQTF:
        """The AUH alone's form at stored frequency ``iw``, depth z (m) and ``heading`` (rad)."""
        return rotate_qtf(self.alone_pair(iw, z)[1], heading)

    def two_waves(self, iw: int, z: float, beta: float, theta: float, amplitude: complex) -> DriftQTF:
        """The AUH alone in a unit wave toward β and a second toward θ of complex ``amplitude`` (phase at the CG).

        With c = (1, a): F̄ = Q(β, β) + |a|² Q(θ, θ) + 2 Re(a Q(β, θ)), Q(β, θ) = R(β) Q(0, θ − β).
        """
        pair, q0 = self.alone_pair(iw, z)
        a = complex(amplitude)
        cross = rotation_about_z(beta) @ periodic_interp(pair, theta - beta)
        qb, qt = rotate_qtf(q0, beta), rotate_qtf(q0, theta)
        return DriftQTF(qb.ww + abs(a) ** 2 * qt.ww + 2.0 * np.real(a * cross), qb.wr + np.conj(a) * qt.wr, qb.rr)

    # --------------------------------------------------------------------------------------------- near
    @cached_property
    def _near_env(self) -> dict[str, np.ndarray]:
        """Multibody and reference forms with the waves' depth decay divided out (over the grid's depths)."""
        ds, db = self.db.ds, self.db
        zg = db.near_axes[2]
        wn = ds["near_omega"].values.astype(float)  # the multibody's (strided) frequencies, onto the database's
        kn = np.array([wavenumber(w, db.cfg.water.depth_m, db.cfg.water.g_m_s2) for w in wn])
        f = np.stack([depth_factor(k, zg, db.cfg.water.depth_m) for k in kn], axis=1)  # (z, ω_near)
        fn = f[None, None, :, :, None, None]
        yh, hm = ds["near_y_half"].values.astype(float), mirror_heading_map(db.headings)
        ww = mirrored_drift(ds["near_drift_ww"].values.astype(float), yh, "ww", hm)
        wr = mirrored_drift(complex_var(ds, "near_drift_wr"), yh, "wr", hm)
        rr = mirrored_drift(complex_var(ds, "near_drift_rr"), yh, "rr", hm)
        env = {"ww": ww / fn**2, "wr": wr / fn[..., None], "rr": rr}
        ref = {"ref_ww": ds["near_alone_drift_ww"].values.astype(float) / (f**2)[..., None],
               "ref_wr": complex_var(ds, "near_alone_drift_wr") / f[..., None, None],
               "ref_rr": complex_var(ds, "near_alone_drift_rr")}
        out = {k: interp_axis(v, wn, db.omegas, axis=3) for k, v in env.items()}
        out.update({k: interp_axis(v, wn, db.omegas, axis=1) for k, v in ref.items()})
        return out

    def _near(self, iw: int, p: np.ndarray, h: float) -> DriftQTF:
        db, env = self.db, self._near_env
        xg, yg, zg = db.near_axes
        br = [bracket(xg, p[0]), bracket(yg, p[1]), bracket(zg, p[2])]
        f = float(self._depth_factors(iw, p[2]))
        bz = br[2:]
        ref0 = DriftQTF(multilinear(env["ref_ww"][:, iw], bz) * f * f, multilinear(env["ref_wr"][:, iw], bz) * f,
                        multilinear(env["ref_rr"][:, iw], bz))
        ww = multilinear(env["ww"][:, :, :, iw], br) * f * f  # (h, 6)
        wr = multilinear(env["wr"][:, :, :, iw], br) * f  # (h, 6, 5)
        rr = multilinear(env["rr"][:, :, :, iw], br)
        j0, j1, th = db.heading_bracket(h)
        inc = []
        for j in (j0, j1):  # the ship's increment at the two stored headings, each against its own reference
            ref = rotate_qtf(ref0, float(db.headings[j]))
            inc.append(DriftQTF(ww[j] - ref.ww, wr[j] - ref.wr, rr - ref.rr))
        al = self.alone(iw, p[2], h)
        return DriftQTF(*(a + (1 - th) * b + th * c for a, b, c in zip(al, inc[0], inc[1], strict=True)))

    # ---------------------------------------------------------------------------------------------- far
    def ship_wave(self, iw: int, p: np.ndarray, h: float, ship_xi: np.ndarray) -> tuple[float, complex]:
        """Direction θ (rad) and amplitude a (phase at the AUH's CG) of the ship's wave at ``p``, taken as plane.

        θ is the direction of the local horizontal velocity (a plane wave's is along its travel; the sign from
        u_h·e = −i u_z, our convention): beside the long side the reflected wave leaves specularly, not away from
        the nearest hull point (which left 54 % of the flow unexplained at (0, −8) m, 3.4 rad/s, 45°, against 16 %);
        a is the amplitude that fits the velocity best.
        """
        db = self.db
        w, k = float(db.omegas[iw]), float(db.k[iw])
        u = db.ship_wave_velocity(iw, p, h, ship_xi) / complex(incident_phase(k, h, p[0], p[1]))
        theta = travel_direction(u)
        upw = plane_wave_kinematics(w, k, float(p[2]), db.cfg.water.g_m_s2, theta, db.cfg.water.depth_m)[0]
        return theta, complex(np.vdot(upw, u) / np.vdot(upw, upw))

    def _far(self, iw: int, p: np.ndarray, h: float, ship_xi: np.ndarray) -> DriftQTF:
        theta, a = self.ship_wave(iw, p, h, ship_xi)
        return self.two_waves(iw, float(p[2]), h, theta, a)

    # -------------------------------------------------------------------------------------------- public
    def qtf(self, pos_s: Sequence[float] | np.ndarray, omega: float, heading: float, model: str = "blend"
            ) -> DriftQTF:
        """The AUH's drift form at a position (m, ship frame), frequency (rad/s) and heading (rad).

        ``model``: ``blend`` (default), ``near`` or ``far`` forced, or ``alone`` (the ship left out).
        """
        db = self.db
        p, omega, h, w_near = db.check_query(pos_s, omega, heading, model)
        i0, i1, t = bracket(db.omegas, omega)
        out = [np.zeros(6), np.zeros((6, MOTIONS), dtype=complex), np.zeros((6, MOTIONS, MOTIONS), dtype=complex)]
        for iw, wt in ((i0, 1.0 - t), (i1, t)):
            if wt == 0.0:
                continue
            parts: list[tuple[float, DriftQTF]] = []
            if model == "alone":
                parts.append((1.0, self.alone(iw, p[2], h)))
            if w_near > 0.0:
                parts.append((w_near, self._near(iw, p, h)))
            if model != "alone" and w_near < 1.0:
                parts.append((1.0 - w_near, self._far(iw, p, h, ship_rao(db, float(db.omegas[iw]), h))))
            for wp, q in parts:
                for n in range(3):
                    out[n] = out[n] + wt * wp * q[n]
        return DriftQTF(*out)


class DriftLoad(NamedTuple):
    """Mean drift loads (n, 6) per m² of wave amplitude over frequencies, in two frames, and the RAO used."""

    omegas: np.ndarray
    """(n,) rad/s."""
    earth: np.ndarray
    """(n, 6) earth (ship) axes, moment about the AUH's mean CG, N/m² and N·m/m²."""
    body: np.ndarray
    """(n, 6) AUH body axes, moment about its moving CG (what the vehicle's slow dynamics feel)."""
    rao: np.ndarray
    """(n, 6) complex motion RAO (zero for a fixed AUH)."""


def auh_drift(db: HydroDatabase, pos_s: Sequence[float], omegas: Sequence[float] | np.ndarray, heading: float, *,
              damping: ExtraDamping | None = None, fixed: bool = False, model: str = "blend",
              drift: DriftModel | None = None) -> DriftLoad:
    """Mean drift loads on the AUH at ``pos_s`` (m, ship frame) in regular waves of ``omegas`` (rad/s), ``heading``.

    The AUH moves on its first-order RAO (:func:`hydro.freq.rao.auh_rao` with ``damping``), or is held (``fixed``).
    ``model`` as in :meth:`DriftModel.qtf` (``alone``: no ship).
    """
    dm = drift or DriftModel(db)
    p = np.asarray(pos_s, dtype=float)
    earth, body, raos = [], [], []
    for w in np.asarray(omegas, dtype=float):
        q = dm.qtf(p, float(w), heading, model=model)
        if fixed:
            xi = np.zeros(6, dtype=complex)
            earth.append(q.ww)
            body.append(q.ww.copy())
            raos.append(xi)
            continue
        alone = model == "alone"
        c = db.coefficients(p, float(w), heading, model=model)
        xs = np.zeros(6, dtype=complex) if alone else ship_rao(db, float(w), heading)
        xi = auh_rao(db, tuple(p), float(w), heading, alone=alone, damping=damping, model="blend" if alone else model,
                     ship_xi=None if alone else xs, coefficients=c)
        k = wavenumber(float(w), db.cfg.water.depth_m, db.cfg.water.g_m_s2)
        phase = complex(incident_phase(k, float(np.mod(heading, 2 * np.pi)), p[0], p[1]))
        first = (c.excitation + c.coupling @ xs) / phase + (w * w * c.added_mass - 1j * w * c.damping) @ xi
        e = q.load(xi)
        earth.append(e)
        body.append(body_axes(e, xi, first))
        raos.append(xi)
    return DriftLoad(np.asarray(omegas, dtype=float), np.array(earth), np.array(body), np.array(raos))

