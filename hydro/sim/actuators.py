"""The AUH's actuators in the kernel.

Four vectoring rim thrusters (first-order lags, saturation) and two buoyancy engines (rate-limited, saturated
volume), turned into a body-frame wrench (:func:`actuate`).
"""

from __future__ import annotations

import math

from hydro.sim.jit import FASTMATH, hot  # noqa: F401  (FASTMATH re-exported)


@hot(fastmath=True)
def actuate(m, act, cmd, dt, lag, trig, tau):
    """Advance the actuator states one step toward the commands and return their body-frame wrench in tau.

    ``lag`` (8,): the per-step first-order factors 1 − e^{−dt/τ}; ``trig`` (4, 3): the last vectoring angle
    with its cosine and sine (recomputed only when the angle moves).
    """
    for i in range(4):
        tmax, vmax = m.thr_lim[i, 0], m.thr_lim[i, 2]
        tc = min(max(cmd[i], -tmax), tmax)
        act[i] += lag[i] * (tc - act[i])
        ac = min(max(cmd[4 + i], -vmax), vmax)
        act[4 + i] += lag[4 + i] * (ac - act[4 + i])
        if abs(act[4 + i] - trig[i, 0]) > 1e-12:
            trig[i, 0], trig[i, 1], trig[i, 2] = act[4 + i], math.cos(act[4 + i]), math.sin(act[4 + i])
    for i in range(2):
        vmax, rmax = m.eng_lim[i, 0], m.eng_lim[i, 1]
        rate = min(max(cmd[8 + i], -rmax), rmax)
        act[8 + i] = min(max(act[8 + i] + rate * dt, -vmax), vmax)
    for d in range(6):
        tau[d] = 0.0
    for i in range(4):
        ca, sa = trig[i, 1], trig[i, 2]
        f0 = act[i] * ca * m.thr_dir[i, 0]
        f1 = act[i] * ca * m.thr_dir[i, 1]
        f2 = act[i] * sa
        px, py, pz = m.thr_pos[i, 0], m.thr_pos[i, 1], m.thr_pos[i, 2]
        tau[0] += f0
        tau[1] += f1
        tau[2] += f2
        tau[3] += py * f2 - pz * f1
        tau[4] += pz * f0 - px * f2
        tau[5] += px * f1 - py * f0
