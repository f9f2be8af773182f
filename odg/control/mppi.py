"""MPPI local planner (beyond the paper): a classical baseline next to the learned policy.

Where the learned methods turn the active waypoint into NoMaD samples and a PD waypoint, this
planner (``method=mppi``, Nav2's MPPI controller in spirit) optimises the velocity command
itself: pytorch-mppi's :class:`pytorch_mppi.MPPI` samples ``num_samples`` control sequences of
``horizon`` steps around the previous solution, rolls each out through a unicycle model and
weights them by the cost below. Everything is in the body frame of the current odometry pose
(x forward, y left), the frame of the onboard BEV (:mod:`odg.mapping.bev`), so the costmap is
that BEV (or the obstacle memory's, when a ``memory`` is configured) without any transform.

Cost of a rollout ``p_1..p_T`` (positions), ``theta_t`` (headings), ``u_0..u_{T-1}``, on the
costmap of :mod:`odg.mapping.bev_costmap` (``D``: obstacle-aware distance to the active
waypoint g over the BEV, ``C``: the cost of the BEV cell under the robot centre):

* goal / progress: ``w_goal * mean_t D(p_t) + w_terminal * D(p_T)``; D is geodesic, so a rollout
  that goes around an obstacle seen on the straight line to g makes progress;
* heading: ``w_heading * mean_t (1 - cos(bearing_t(g) - theta_t))`` while ``|p_t - g| >
  heading_radius`` (turn toward the waypoint rather than drive off);
* obstacles: ``sum_t C(p_t)``: ``w_collision`` per step with the footprint on an obstacle, a
  clearance term decaying with the distance to it, ``w_unknown`` per step on unknown cells;
* smoothness: ``w_smooth * mean_t ((dv / max_v)^2 + (dw / max_w)^2)``, the first difference
  taken against the command executed last.

The information-theoretic action term of MPPI, ``lambda * u^T Sigma^-1 eps``, is scaled by its
own ``gamma`` instead of the temperature ``lambda`` (Nav2's MPPI does the same): with lambda it
outweighs the path costs and pulls the nominal speed to zero (at max_v, sigma_v = 0.1 and 12
steps it adds ~36 to the exponent, against ~10 for 0.3 m more progress).

Besides the Gaussian samples around the previous solution, every cycle also rolls out a fixed
lattice of "turn, then go straight" sequences (``primitives_v`` fractions of max_v x
``primitives_w`` turn rates in [-max_w, max_w], held ``primitives_turn_steps`` steps, then max_v
straight on; pytorch-mppi's ``specific_action_sampler``, like the trajectory set of Nav2's DWB):
Gaussian samples around a standing start rarely hold a turn long enough to face a waypoint
behind, and a head-on obstacle splits them into a left and a right group whose weighted mean is
straight on again (MPPI's symmetric local minimum); one lattice sequence that clears one side
ends either.

Commands lie in ``[v_min, max_v] x [-max_w, max_w]`` (the samples are clamped there and the
command is their convex combination). Sampling noise comes from a torch RNG state of the
planner's own, seeded by the episode seed in :meth:`reset` and swapped in under
:func:`torch.random.fork_rng`, so a run is deterministic and the global torch RNG is untouched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from odg.mapping.bev import BEVGrid
from odg.mapping.bev_costmap import bev_costmap
from odg.planning.waypoints import body_xy


@dataclass
class LocalPlan:
    """One cycle's output: the command and, for logging, what it was chosen from."""

    v: float
    w: float
    plan_xy: np.ndarray  # (T, 2) body-frame positions of the optimised control sequence
    rollouts_xy: np.ndarray  # (n, T, 2) the n lowest-cost sampled rollouts, body frame
    cost: float  # the lowest sampled cost this cycle

    @property
    def positions_m(self) -> np.ndarray:
        """(1 + n, T, 2): the plan, then the logged rollouts (the loop's "samples"; 0 is executed)."""
        return np.concatenate([self.plan_xy[None], self.rollouts_xy], axis=0)


def _primitives(max_v: float, max_w: float, fractions_v: tuple, n_w: int, turn_steps: tuple,
                horizon: int) -> torch.Tensor:
    """(n, horizon, 2) command sequences: ``(f * max_v, w)`` for ``k`` steps, then straight on at
    max_v, for every f in ``fractions_v``, ``n_w`` turn rates w in [-max_w, max_w] and k in
    ``turn_steps`` (k >= horizon: a constant arc)."""
    ws = np.linspace(-max_w, max_w, n_w) if n_w > 1 else np.zeros(max(n_w, 0))
    seqs = []
    for f in fractions_v:
        for w in ws:
            for k in sorted({min(int(k), horizon) for k in turn_steps}):
                seq = np.tile([max_v, 0.0], (horizon, 1))
                seq[:k] = (f * max_v, w)
                seqs.append(seq)
    return torch.tensor(np.array(seqs).reshape(-1, horizon, 2), dtype=torch.float32)


def _mppi_class():
    """:class:`pytorch_mppi.MPPI` with the action term weighted by ``gamma`` (module doc)."""
    from pytorch_mppi import MPPI

    from pytorch_mppi.mppi import SpecificActionSampler

    class Fixed(SpecificActionSampler):
        def __init__(self, actions: torch.Tensor):
            super().__init__()
            self.actions = actions

        def sample_trajectories(self, state, info):
            return self.actions

    class GammaMPPI(MPPI):
        def __init__(self, *args, gamma: float = 0.0, **kw):
            self.gamma = float(gamma)
            super().__init__(*args, **kw)

        def _setup_action_cost_fn(self):  # pytorch-mppi's hook for this term (called in __init__)
            inv = torch.linalg.inv(self.noise_sigma)
            self._compute_action_cost = lambda noise: self.gamma * noise @ inv

    return GammaMPPI, Fixed


class MPPIPlanner:
    """Local planner ``plan(pose, active, d_hat, bev, dt) -> LocalPlan`` (see the module doc)."""

    def __init__(
        self,
        max_v: float = 0.31,
        max_w: float = 1.9,
        v_min: float = 0.0,
        horizon: int = 12,
        num_samples: int = 256,
        iterations: int = 1,
        temperature: float = 0.1,
        gamma: float = 0.015,
        primitives_v: tuple = (0.0, 0.5, 1.0),
        primitives_w: int = 9,
        primitives_turn_steps: tuple = (3, 6, 12),
        noise_v: float = 0.1,
        noise_w: float = 0.8,
        w_goal: float = 1.0,
        w_terminal: float = 2.0,
        w_heading: float = 0.1,
        heading_radius: float = 0.3,
        w_collision: float = 100.0,
        w_clearance: float = 0.5,
        clearance_decay: float = 10.0,
        w_unknown: float = 0.05,
        unknown_factor: float = 1.0,
        obstacle_factor: float = 50.0,
        inflation_factor: float = 2.0,
        w_smooth: float = 0.2,
        log_rollouts: int = 3,
        threads: int | None = 1,
    ) -> None:
        if not (max_v > 0 and max_w > 0 and v_min <= max_v):
            raise ValueError(f"need max_v > 0, max_w > 0, v_min <= max_v; got {max_v}, {max_w}, {v_min}")
        self.max_v, self.max_w, self.v_min = float(max_v), float(max_w), float(v_min)
        self.horizon, self.iterations, self.log_rollouts = int(horizon), int(iterations), int(log_rollouts)
        self.w = dict(goal=w_goal, terminal=w_terminal, heading=w_heading, smooth=w_smooth)
        self.heading_radius = float(heading_radius)
        self.costmap_kw = dict(w_collision=w_collision, w_clearance=w_clearance, clearance_decay=clearance_decay,
                               w_unknown=w_unknown, unknown_factor=unknown_factor, obstacle_factor=obstacle_factor,
                               inflation_factor=inflation_factor)
        self.threads = None if threads is None else int(threads)
        self.dtype = torch.float32
        self._dt = 0.25
        self._goal = torch.zeros(2, dtype=self.dtype)
        self._u_prev = torch.zeros(2, dtype=self.dtype)
        self._map = None  # (cell cost, goal distance, origin, resolution) as tensors; None: no BEV
        mppi_cls, fixed = _mppi_class()
        prim = _primitives(self.max_v, self.max_w, tuple(float(f) for f in primitives_v), int(primitives_w),
                           tuple(int(k) for k in primitives_turn_steps), self.horizon)
        if len(prim) >= num_samples:
            raise ValueError(f"num_samples={num_samples} must exceed the {len(prim)} primitives")
        self._mppi = mppi_cls(
            self._dynamics, self._running_cost, nx=3,
            noise_sigma=torch.diag(torch.tensor([noise_v ** 2, noise_w ** 2], dtype=self.dtype)),
            num_samples=int(num_samples), horizon=self.horizon, lambda_=float(temperature),
            u_min=torch.tensor([self.v_min, -self.max_w], dtype=self.dtype),
            u_max=torch.tensor([self.max_v, self.max_w], dtype=self.dtype),
            U_init=torch.zeros(self.horizon, 2, dtype=self.dtype),
            terminal_state_cost=self._rollout_cost, gamma=gamma,
            specific_action_sampler=fixed(prim) if len(prim) else None,
        )
        self.reset(0)

    # ------------------------------------------------------------------ model and cost
    def _dynamics(self, s: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
        """Unicycle, midpoint heading over one step of ``dt``."""
        v, w = u[:, 0], u[:, 1]
        mid = s[:, 2] + 0.5 * w * self._dt
        return torch.stack((s[:, 0] + v * self._dt * torch.cos(mid), s[:, 1] + v * self._dt * torch.sin(mid),
                            s[:, 2] + w * self._dt), dim=1)

    @staticmethod
    def _running_cost(s: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
        return torch.zeros(s.shape[0], dtype=s.dtype)  # every term is computed on the whole rollout

    def costs(self, states: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Cost (K,) of rollouts ``states`` (K, T, 3) under controls ``actions`` (K, T, 2)."""
        w = self.w
        xy, th = states[..., :2], states[..., 2]
        rel = self._goal - xy
        dist = torch.linalg.vector_norm(rel, dim=-1)
        err = torch.atan2(rel[..., 1], rel[..., 0]) - th
        c = w["heading"] * ((1 - torch.cos(err)) * (dist > self.heading_radius)).mean(1)
        if self._map is None:  # no BEV: straight-line distance, nothing known about obstacles
            dist_map = dist
        else:
            cell, goal_dist, (ox, oy), res = self._map
            rows, cols = cell.shape
            ci = torch.floor((xy[..., 0] - ox) / res).long().clamp(0, cols - 1)
            ri = torch.floor((xy[..., 1] - oy) / res).long().clamp(0, rows - 1)
            c = c + cell[ri, ci].sum(1)
            dist_map = goal_dist[ri, ci]
        c = c + w["goal"] * dist_map.mean(1) + w["terminal"] * dist_map[:, -1]
        du = torch.diff(torch.cat((self._u_prev.expand(actions.shape[0], 1, 2), actions), dim=1), dim=1)
        du = du / torch.tensor([self.max_v, self.max_w], dtype=self.dtype)
        return c + w["smooth"] * (du ** 2).sum(-1).mean(1)

    def _rollout_cost(self, states: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        return self.costs(states[0], actions[0])  # pytorch-mppi passes (M=1, K, T, .)

    # ------------------------------------------------------------------ episode interface
    def reset(self, seed: int = 0) -> None:
        """Forget the previous solution; seed the sampling noise with the episode seed."""
        self._mppi.U = torch.zeros(self.horizon, 2, dtype=self.dtype)
        self._u_prev = torch.zeros(2, dtype=self.dtype)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(seed))
            self._rng = torch.get_rng_state()

    def plan(self, pose, active, d_hat, bev: BEVGrid | None, dt: float) -> LocalPlan:
        """The command toward ``active`` (world xy) from odometry ``pose`` (x, y, yaw) on the
        body-frame ``bev``; ``d_hat`` (the body-frame direction to ``active``) is implied by them."""
        self._dt = float(dt)
        self._goal = torch.tensor(body_xy(pose, np.asarray(active, dtype=np.float64)[:2]), dtype=self.dtype)
        if bev is None:
            self._map = None
        else:
            cm = bev_costmap(bev, self._goal.numpy().astype(np.float64), **self.costmap_kw)
            self._map = (torch.from_numpy(cm.cell_cost), torch.from_numpy(cm.goal_dist), cm.origin_xy, cm.resolution)
        x0 = torch.zeros(3, dtype=self.dtype)
        m = self._mppi
        threads = torch.get_num_threads()
        try:  # tiny tensors: one thread is fastest, and the loop's other threads stay as they were
            if self.threads is not None:
                torch.set_num_threads(self.threads)
            with torch.random.fork_rng(devices=[]):
                torch.set_rng_state(self._rng)
                for i in range(self.iterations):
                    u = m.command(x0, shift_nominal_trajectory=(i == 0))
                self._rng = torch.get_rng_state()
                plan_xy = m.get_rollouts(x0)[0, :, :2].numpy().astype(np.float64)
        finally:
            torch.set_num_threads(threads)
        v = float(np.clip(float(u[0]), self.v_min, self.max_v))
        w = float(np.clip(float(u[1]), -self.max_w, self.max_w))
        self._u_prev = torch.tensor([v, w], dtype=self.dtype)
        n = min(self.log_rollouts, m.K)
        best = torch.topk(m.cost_total, n, largest=False).indices if n else torch.zeros(0, dtype=torch.long)
        rollouts = m.states[0, best, :, :2].numpy().astype(np.float64)
        return LocalPlan(v, w, plan_xy, rollouts, float(m.cost_total.min()))
