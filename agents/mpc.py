"""A linear MPC baseline on the LQR's plant, with the thrusters' limits as constraints, solved by OSQP.

At each step, for each env, from the state x₀ (:class:`~agents.baselines.LQRPolicy`'s: integral, position and
attitude errors, relative velocities and rates, the lagging wrench) and the feedforward wrench f (the station's
acceleration times the model's mass), it solves

    min  Σₖ₌₀^{N−1} (xₖᵀ Q xₖ + vₖᵀ R vₖ) + x_Nᵀ P x_N     over v₀ … v_{N−1}, the wrench less f,
    s.t. x_{k+1} = A_d x_k + B_d (vₖ + f)  (the feedback part drives the model: f cancels the station's
         acceleration in the relative motion, as the LQR's feedforward does),
         |vₖ + f| ≤ the action's range per axis, and each thruster's thrust ≤ T_max,

with Q, R the LQR's (:func:`~agents.baselines.lqr_cost`), P the Riccati solution (so that without active
constraints the first move is the LQR's, −K x₀: the test of this module) and A_d, B_d
:func:`~agents.baselines.lqr_plant`. The thrust limit is linear through the allocation the env applies
(:mod:`auh_gym.allocation`): thruster i's components (h_i, v_i) = B⁺ τ must lie in the regular octagon inscribed in
the circle of radius T_max (an inner bound: within 1 − cos(π/8) = 7.6 % of the circle), 16 rows per step.

The QP is condensed (the wrenches are the variables, in action units), its Hessian is the same at every step.
Where the unconstrained optimum U* = −H⁻¹F x₀ keeps every limit over the horizon it is the QP's solution and no
solver runs (most steps near the station). Otherwise each env's OSQP solver — set up once, updated with the new
linear term and bounds — solves it, warm-started from its last solution. A solve that does not converge falls
back on the LQR's clipped move (counted in :attr:`MPCPolicy.fallbacks`).

The *oracle* (``privileged=True``) is the same controller on the env's true state (the privileged block, with the
station's true acceleration fed forward as the sensors' is): what this design on these actuators reaches with
perfect knowledge, the bound of the leaderboard. (Feeding the heave's forward too, 405 kg × the station's
acceleration, did worse on the standard set: 57 % against 70 %, with 21 hull collisions and 29 episodes that left
the area: docs/agents.md.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from agents.baselines import (
    EnvFacts,
    LQRPolicy,
    LQRWeights,
    lqr_cost,
)
from agents.navigation import NavConfig
from auh_gym.allocation import OCTAGON_INRADIUS, octagon_rows
from hydro.sim.linear import LinearModel


@dataclass(frozen=True)
class MPCSettings:
    """Horizon and solver settings of :class:`MPCPolicy`."""

    horizon_steps: int = 15
    """Prediction horizon in control steps (1.5 s at 0.1 s: the lags and half a roll period; P covers the rest)."""
    eps: float = 1e-4
    """OSQP's absolute and relative tolerance (in action units: 1e-4 of each axis's range)."""
    max_iter: int = 400
    """OSQP's iteration limit per solve."""
    free_first: bool = True
    """Take the unconstrained optimum where it keeps every limit (exact, and no solve); False: always OSQP."""

    def __post_init__(self) -> None:
        if not (isinstance(self.horizon_steps, int) and 1 <= self.horizon_steps <= 200):
            raise ValueError(f"horizon_steps = {self.horizon_steps!r}; allowed: an integer in [1, 200]")
        if not (0.0 < self.eps < 1.0):
            raise ValueError(f"eps = {self.eps!r}; allowed: 0 < eps < 1")
        if not (isinstance(self.max_iter, int) and self.max_iter >= 1):
            raise ValueError(f"max_iter = {self.max_iter!r}; allowed: an integer ≥ 1")


def condensed_qp(ad: np.ndarray, bd: np.ndarray, q: np.ndarray, r: np.ndarray, p: np.ndarray, horizon: int,
                 scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hessian H (N·m, N·m) and the linear map F (N·m, n) of the condensed cost ½UᵀHU + Uᵀ F x₀ (U in action units).

    The predicted states are X = S_x x₀ + S_u D U with D = diag(scale) per step; the cost is XᵀQ̄X + UᵀDR̄DU with
    Q̄ = diag(Q, …, Q, P) over x₁ … x_N (x₀'s own cost is a constant), so H = 2(S_uᵀQ̄S_u + R̄) in action units.
    """
    n, m = bd.shape
    sx = np.zeros((horizon * n, n))
    su = np.zeros((horizon * n, horizon * m))
    power = np.eye(n)
    for k in range(horizon):
        power = ad @ power
        sx[k * n:(k + 1) * n] = power
    for k in range(horizon):
        block = bd.copy()
        for j in range(k, horizon):  # x_{j+1} depends on u_k through A^{j−k} B
            su[j * n:(j + 1) * n, k * m:(k + 1) * m] = block
            block = ad @ block
    qbar = np.kron(np.eye(horizon), q)
    qbar[-n:, -n:] = p
    d = np.kron(np.eye(horizon), np.diag(scale))
    su = su @ d
    hess = 2.0 * (su.T @ qbar @ su + d @ np.kron(np.eye(horizon), r) @ d)
    lin = 2.0 * su.T @ qbar @ sx
    return 0.5 * (hess + hess.T), lin


def thrust_rows(allocation: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """G (16, 6): :func:`auh_gym.allocation.octagon_rows` per unit of each action (|G a| ≤ T_max cos(π/8))."""
    return octagon_rows(np.asarray(allocation, dtype=float) * scale)


class MPCPolicy(LQRPolicy):
    """Linear MPC on :func:`~agents.baselines.lqr_plant` under the actuators' limits (module docstring).

    With ``privileged=True`` it is the oracle: its state is the true one (:class:`~agents.baselines.LQRPolicy`'s
    ``privileged``).
    """

    def __init__(self, facts: EnvFacts, model: LinearModel | None = None, weights: LQRWeights | None = None,
                 nav: NavConfig | None = None, settings: MPCSettings | None = None, privileged: bool = False) -> None:
        import scipy.sparse as sp
        from threadpoolctl import threadpool_limits

        if facts.allocation is None:
            raise ValueError("facts.allocation is None; the MPC needs the env's allocation (EnvFacts.of(env))")
        super().__init__(facts, model, weights, nav, privileged)
        self.settings = settings or MPCSettings()
        self.scale = np.asarray(facts.force_scale_n, dtype=float)
        q, r = lqr_cost(self.w)
        with threadpool_limits(1):  # the same round-off in every process (as lqr_design)
            self.hess, self.lin = condensed_qp(self.ad, self.bd, q, r, self.riccati, self.settings.horizon_steps,
                                               self.scale)
            self.free = -np.linalg.solve(self.hess, self.lin)  # the unconstrained optimum U* = −H⁻¹ F x₀ (N·m, n)
        nh = self.settings.horizon_steps
        g = thrust_rows(np.asarray(facts.allocation), self.scale)
        self.g = g
        self.limit = facts.max_thrust_n * OCTAGON_INRADIUS
        self.cons = sp.vstack([sp.identity(nh * 6), sp.kron(sp.identity(nh), sp.csc_matrix(g))]).tocsc()
        self.solvers: list[object] = []
        self.fallbacks = 0
        self.solves = 0
        self.unconstrained = 0
        """Counts: solves that fell back on the LQR, OSQP solves, steps whose unconstrained optimum kept the limits."""

    def _solver(self, i: int) -> object:
        import osqp
        import scipy.sparse as sp

        while len(self.solvers) <= i:
            nh = self.settings.horizon_steps
            s = osqp.OSQP()
            big = np.full(self.cons.shape[0], 1e3)
            s.setup(P=sp.triu(sp.csc_matrix(self.hess)).tocsc(), q=np.zeros(nh * 6), A=self.cons, l=-big, u=big,
                    eps_abs=self.settings.eps, eps_rel=self.settings.eps, max_iter=self.settings.max_iter,
                    warm_starting=True, polishing=False, verbose=False)
            self.solvers.append(s)
        return self.solvers[i]

    def _command(self, x: np.ndarray, ff: np.ndarray) -> np.ndarray:
        nh = self.settings.horizon_steps
        out = super()._command(x, ff)  # the LQR's move: the fallback
        ff_a = ff / self.scale
        lin_all = np.einsum("ij,nj->ni", self.lin, x)  # (n, N·m)
        free = np.einsum("ij,nj->ni", self.free, x)  # unconstrained optima: the optimum wherever they keep the limits
        for i in range(x.shape[0]):
            lo_box, hi_box = np.tile(-1.0 - ff_a[i], nh), np.tile(1.0 - ff_a[i], nh)
            gf = self.g @ ff_a[i]
            lo_thr, hi_thr = np.tile(-self.limit - gf, nh), np.tile(self.limit - gf, nh)
            thr = (free[i].reshape(nh, 6) @ self.g.T).ravel()
            if self.settings.free_first and (np.all(free[i] >= lo_box) and np.all(free[i] <= hi_box)
                                             and np.all(thr >= lo_thr) and np.all(thr <= hi_thr)):
                out[i] = (free[i, :6] + ff_a[i]) * self.scale
                self.unconstrained += 1
                continue
            s = self._solver(i)
            s.update(q=lin_all[i], l=np.concatenate([lo_box, lo_thr]),  # type: ignore[attr-defined]
                     u=np.concatenate([hi_box, hi_thr]))
            res = s.solve(raise_error=False)  # type: ignore[attr-defined]
            self.solves += 1
            if res.info.status_val not in (1, 2) or res.x is None or not np.all(np.isfinite(res.x)):
                self.fallbacks += 1
                continue
            out[i] = (res.x[:6] + ff_a[i]) * self.scale
        return out
