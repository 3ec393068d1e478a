"""Two truths of the two-layer model (hydro.sim), each checked against a route independent of the kernel.

- the speed at which the Munk moment overcomes the disc's pitch restoring, from the hand-linearised manoeuvring
  equations (eigenvalues of the linear system), against the onset of pitch growth in simulation;
- the first-order wave load the kernel applies to an AUH moving through the ship's near field, against
  :meth:`HydroDatabase.coefficients` (plus the ship's radiation on its RAO) at the AUH's own position and time.
"""

import math

import numpy as np
import pytest

from hydro.constants import wavenumber
from hydro.freq.rao import ship_rao
from hydro.sea.synthesis import SeaState
from hydro.sim import kernel as K
from hydro.sim import model as SM
from hydro.sim.config import DampingConfig, SimConfig, TableConfig

LON = (0, 2, 4)
"""The longitudinal DOFs: surge, heave, pitch."""


def _regular(w, h, a, phase=0.3):
    return SeaState(omega=np.array([w]), k=np.array([wavenumber(w)]), amplitude=np.array([a]),
                    phase=np.array([phase]), heading=np.array([h]))


def _longitudinal_matrices(mass, lind, k55, u_speed):
    """E ẋ = F x, x = (δu, w, q, θ): the manoeuvring layer linearised about steady surge U (see the test)."""
    m = mass
    d = lind
    e = np.eye(4)
    e[:3, :3] = m[np.ix_(LON, LON)]
    f = np.zeros((4, 4))
    f[:3, :3] = -d[np.ix_(LON, LON)]
    f[0, 2] += -u_speed * m[2, 0]  # surge:  −(δω × p_t0)_x = −U M31 q
    f[1, 2] += u_speed * m[0, 0]  # heave:  −(δω × p_t0)_z = +U M11 q
    f[2, 0] += 2.0 * u_speed * m[2, 0]  # pitch:  −(δv × p_t0)_y − (v0 × δp_t)_y
    f[2, 1] += u_speed * (m[2, 2] - m[0, 0])  # the Munk moment (A33 − A11) U w
    f[2, 2] += u_speed * m[2, 4]
    f[2, 3] = -k55  # hydrostatic restoring −ρgV·BG θ
    f[3, 2] = 1.0  # θ̇ = q
    return e, f


def _linear_growth_rate(mass, lind, k55, u_speed):
    """The largest real part of the linear system's eigenvalues, 1/s."""
    e, f = _longitudinal_matrices(mass, lind, k55, u_speed)
    return float(np.max(np.linalg.eigvals(np.linalg.solve(e, f)).real))


def _bisect(unstable, lo, hi, n):
    assert not unstable(lo) and unstable(hi)
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
    return 0.5 * (lo + hi)


def test_pitch_instability_speed_of_the_linearised_model_is_the_simulated_onset(default_db):
    """Calm water, the AUH alone and deep: pitch grows above the speed where the linearised system turns unstable.

    Derivation (body axes about the CG, the kernel's Kirchhoff form with M = M_RB + A∞ and p = Mν the impulses,
    no current): M ν̇ = f, f_t = −ω × p_t, f_r = −ω × p_r − v × p_t − D_lin ν − g(q̄), with p_t, p_r the
    translational and angular parts of p, rigid body and added mass together. About ν0 = (U, 0, 0, 0, 0, 0),
    ω0 = 0, p_t0 = U (M11, M21, M31), p_r0 = U (M41, M51, M61), small δν = (δu, 0, w, 0, q, 0) and pitch θ:

        δf_t = −δω × p_t0,   δf_r = −δω × p_r0 − δv × p_t0 − v0 × δp_t,   δp_t = M_t δν,

    whose longitudinal components are (δω = (0, q, 0), δv = (δu, 0, w); the lateral ones vanish for the
    disc, whose M has no longitudinal-lateral products)

        surge   X = −U M31 q
        heave   Z = +U M11 q                                           (the Coriolis force on the surge impulse)
        pitch   M = U (M33 − M11) w + 2U M31 δu + U M35 q   (M33 − M11 = A33 − A11: the Munk moment)

    plus −D_lin δν and the hydrostatic restoring −ρgV·BG sin θ ≈ −K55 θ (neutral buoyancy: the weight and the
    buoyancy are a pure couple), and θ̇ = q. With x = (δu, w, q, θ): E ẋ = F x, E = diag(M_lon, 1), M_lon the
    surge-heave-pitch block of M (its surge-pitch product A15 couples δu to q̇; δu itself meets no force
    when M31 = 0 and D11 = 0). Two eigenvalues are 0 for every U: the conserved horizontal and vertical
    impulses (no drag, no heave damping). The third crosses zero where the pitch stiffness vanishes: with
    M31 = M35 = 0 the heave equation M33 ẇ = U M11 q gives w = U (M11/M33) θ on the zero-impulse branch, so

        (M55 − M15²/M11) θ̈ + D55 θ̇ + (K55 − U² (A33 − A11) M11/M33) θ = 0,
        U_c = √(K55 M33 / ((A33 − A11) M11)),   M11 = m + A11, M33 = m + A33.

    The heave inertia matters: a body whose velocity kept its direction in space (w = Uθ) would diverge already
    at √(K55/(A33 − A11)); the free disc's heave impulse lets the velocity turn only by M11/M33 of θ.

    Simulation: zero quadratic drag and no linear surge or heave damping (so U is kept without thrust), the
    default pitch damping (ζ = 0.1), pitched θ0 = 1° with the translational impulse horizontal (world
    impulse (M11 U, 0, 0), so the neutral vertical-impulse mode is not excited); grows when |θ| passes 2θ0 within
    60 s (below the onset |θ| ≤ θ0 decays). Bisected on U within [0.2, 1.5] m/s.
    """
    sea = _regular(1.0, 0.0, 0.0)
    pos = np.array([0.0, -30.0, -3.0])
    cfg = SimConfig(damping=DampingConfig(quadratic=(0.0,) * 6), table=TableConfig(half_width_m=0.0,
                                                                                     half_height_m=0.0))
    model = SM.build_model(default_db, cfg, sea, pos, alone=True)
    probe = SM.initial_state(model, sea.amplitude[None], sea.phase[None], pos[None])
    mass = probe.mrb[0] + probe.ainf[0]  # the model's own M_RB and A∞ at the position (heading 0: A_b = A∞)
    lind, ph = probe.lind[0], probe.phys[0]
    assert ph[0] == pytest.approx(ph[1], rel=1e-12)  # neutrally buoyant: restoring is a pure couple
    k55 = ph[0] * ph[2]
    assert lind[0, 0] == lind[2, 2] == 0.0 and lind[4, 4] > 0.0

    # analytic: bisection on the sign of the largest real part, the two structural zeros below the tolerance
    scale = math.sqrt(k55 / mass[4, 4])
    u_lin = _bisect(lambda u: _linear_growth_rate(mass, lind, k55, u) > 1e-9 * scale, 0.05, 3.0, 50)
    closed = math.sqrt(k55 * mass[2, 2] / ((mass[2, 2] - mass[0, 0]) * mass[0, 0]))
    assert u_lin == pytest.approx(closed, rel=1e-6)

    th0 = math.radians(1.0)

    def grows(u_speed):
        s = SM.initial_state(model, sea.amplitude[None], sea.phase[None], pos[None],
                             euler0=np.array([0.0, th0, 0.0]))
        r = np.empty((3, 3))
        K.rotation(s.y[0], 3, r)
        m_s = s.mrb[0] + s.ainf[0]
        s.y[0, 7:10] = np.linalg.solve(m_s[:3, :3], m_s[0, 0] * u_speed * r[0, :])  # p_t = Rᵀ (M11 U, 0, 0)
        res = SM.run(model, s, np.zeros(K.N_COMMANDS), 60.0, 0.1)[0]
        assert res.status == K.STATUS_OK
        return bool(np.abs(res.pose[:, 4]).max() > 2.0 * th0)

    u_sim = _bisect(grows, 0.2, 1.5, 12)
    assert u_sim == pytest.approx(u_lin, rel=0.05)


def test_the_applied_wave_load_is_that_of_the_auhs_own_position(default_db):
    """Driven along the hull at 0.25 m/s (y = −2.4 m, z = −2 m, a regular wave from the bow quarter on its side),
    the load the kernel applies, Re Σ_c X_c P_c (its table's load per unit phasor at the last refresh carried along
    its gradient to within follow_m of the seakeeping reference, times the incident phasor it carries along the
    path), equals
    the database's excitation
    (incident + scattered) plus the ship's radiation on its RAO at the AUH's own slow position and time, within
    1 % of each group's largest (complex: amplitude and phase), at eight points between the table's 1 m nodes.
    A load lagging 0.5 m behind would be off by more than 5 %, the AUH alone by more than 8 %."""
    w, h, a, phase = 1.5, math.radians(135.0), 0.1, 0.3
    sea = _regular(w, h, a, phase)
    y0, z0, u_speed = -2.4, -2.0, 0.25
    cfg = SimConfig(damping=DampingConfig(quadratic=(0.0,) * 6))
    model = SM.build_model(default_db, cfg, sea, (0.0, y0, z0), axes=(np.arange(-1.0, 6.5, 1.0), [y0], [z0]))
    s = SM.initial_state(model, sea.amplitude[None], sea.phase[None], np.array([[-0.6, y0, z0]]),
                         nu0=np.array([u_speed, 0.0, 0.0, 0.0, 0.0, 0.0]))
    xi_ship = ship_rao(default_db, w, h)
    cmd, rec, eta = np.zeros((1, K.N_COMMANDS)), np.zeros((1, 1, K.N_POSE)), np.zeros((1, 1))
    rows = []

    def db_load(q, t, model_name="blend"):
        """The database's complex load at point q (m) and time t (s): its real part is the force, N and N·m."""
        c = default_db.coefficients(q, w, h, model=model_name)
        x = c.excitation if model_name == "alone" else c.excitation + c.coupling @ xi_ship
        return x * a * np.exp(1j * (phase + w * t))

    def rel(x, want):  # per group (forces, moments): the largest error of the DOFs above 10 % of its largest
        out = []
        for g in (slice(0, 3), slice(3, 6)):
            ref = np.abs(want[g]).max()
            out.append(float(np.abs(x[g] - want[g])[np.abs(want[g]) >= 0.1 * ref].max() / ref))
        return out

    for _ in range(8):
        for _ in range(6):  # 3 s, the slow velocity and attitude held (the near hull's A∞ would turn it slowly)
            K.advance(model, s, cmd, round(0.5 / model.sim_dt), 0, rec, eta, 0)
            assert s.status[0] == K.STATUS_OK
            s.y[0, 3:7] = (1.0, 0.0, 0.0, 0.0)
            s.y[0, 7:13] = (u_speed, 0.0, 0.0, 0.0, 0.0, 0.0)
        p, t = s.y[0, :3].copy(), float(s.t[0])
        assert abs(p[1] - y0) < 1e-3 and abs(p[2] - z0) < 1e-3
        got = SM.loads_at(s, 0, s.fol[0])[0] * s.phasor[0, 0]  # the kernel's load now (its real part: the force)
        want = db_load(p, t)
        rows.append((float(p[0]), *rel(got, want), *rel(db_load(p - np.array([0.5, 0.0, 0.0]), t), want),
                     *rel(db_load(p, t, "alone"), want)))
    r = np.array(rows)  # x, error (forces, moments), a 0.5 m lag's error, the ship's share
    assert r[0, 0] < 0.5 and r[-1, 0] > 4.5  # it went along the hull
    assert r[:, 1:3].max() < 0.01, r
    assert r[:, 3:5].max(axis=1).min() > 0.05, r  # a lagging load would fail
    assert r[:, 5:7].max(axis=1).min() > 0.08, r  # the ship's near field, not the open sea
