"""The controller stage: what one control cycle's inputs become as a velocity command.

One interface, :class:`Controller` (``reset(seed)``, ``act(inputs, clock) -> Command``), two parts:

- :class:`GuidedPolicy`: the paper's controller. NoMaD's goal-masked diffusion policy encodes the
  newest frame, samples trajectories with the guidance hook between denoising steps (Eq. 2-6,
  toward the selected direction d̂_trav), an :class:`~odg.control.execution.Execution` rule picks the
  executed sample and waypoint, and NoMaD's PD law turns it into (v, w).
- :class:`LocalPlannerControl`: a classical local planner on the BEV drives instead (beyond the
  paper: :class:`~odg.control.mppi.MPPIPlanner`, ``method=mppi``); no policy is loaded.

Modelled on Nav2's controller plugins (one ``computeVelocityCommands`` per cycle) and
habitat-lab's ``Agent.act``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import torch

from odg.control.execution import Execution
from odg.control.pd import pd_control
from odg.guidance.base import CostGuidance, GuidanceTarget

if TYPE_CHECKING:
    from odg.eval.timing import StageClock
    from odg.selection.traversability import Selection


@dataclass(frozen=True)
class ControlInputs:
    """One cycle's inputs, all in the robot's odometry frame or its body frame."""

    pose: np.ndarray  # (3,) odometry pose (x, y, yaw)
    active: np.ndarray  # (2,) active path waypoint, world frame
    d_hat: np.ndarray  # (2,) desired unit direction d̂, body frame
    selection: "Selection"  # the selector's output; .direction is d̂_trav
    rgb: np.ndarray  # newest onboard RGB frame
    bev: Any  # the perception stage's BEV, or None
    dt: float  # control period (s)
    in_flight: tuple[float, float, float] = (0.0, 0.0, 0.0)  # (v, w, s): the last command, which the drive
    # runs s more seconds before this one takes effect (s: its latency, a calibrated property of the robot, like dt)


@dataclass
class Command:
    """(v, w) and what the loop logs and shows: the executed sample, the PD waypoint (body frame),
    every sample's (or rollout's) positions in metres, and extra per-step log entries."""

    v: float
    w: float
    sample: int
    waypoint: np.ndarray
    positions_m: np.ndarray
    log: dict = field(default_factory=dict)


class Controller(Protocol):
    def reset(self, seed: int) -> None:
        ...

    def act(self, inputs: ControlInputs, clock: "StageClock") -> Command:
        ...


def guidance_target(pose: np.ndarray, active: np.ndarray, direction: np.ndarray,
                    metres_per_unit: float) -> GuidanceTarget:
    """What the guidance steers toward: the (selected) direction and the active waypoint, both in
    the body frame (x forward, y left)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rel = active - pose[:2]
    return GuidanceTarget(direction=np.asarray(direction, dtype=np.float64),
                          waypoint=np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]]),
                          metres_per_unit=metres_per_unit)


class GuidedPolicy:
    """NoMaD sampled with ``guidance`` (Eq. 5-6 in the final ``guide_steps`` denoising steps),
    the executed waypoint by ``execution``, and the PD law within the robot's limits.

    ``policy``: a :class:`~odg.policy.runtime.PolicyRunner` (or a test double with its ``reset``,
    ``observe(rgb)``, ``act(gen, guide, steps)`` and ``metres_per_unit``); the diffusion noise
    comes from a generator seeded by the episode seed."""

    def __init__(self, policy, guidance: CostGuidance, execution: Execution = Execution(), *,
                 max_v: float, max_w: float, waypoint_index: int = 2) -> None:
        self.policy, self.guidance, self.execution = policy, guidance, execution
        self.max_v, self.max_w, self.waypoint_index = float(max_v), float(max_w), int(waypoint_index)
        self._gen = torch.Generator().manual_seed(0)
        self._look: int | None = None  # steps of execution.look_around left (None: not started)

    def reset(self, seed: int) -> None:
        self._gen = torch.Generator().manual_seed(int(seed))
        self.policy.reset()
        self._look = None

    def act(self, inputs: ControlInputs, clock: "StageClock") -> Command:
        with clock("encode"):
            self.policy.observe(inputs.rgb)  # context of frames, goal masked
        with clock("sample"):
            target = guidance_target(inputs.pose, inputs.active, inputs.selection.direction,
                                     self.policy.metres_per_unit)
            g = self.guidance
            out = self.policy.act(self._gen, g.bind(target) if g.active else None, g.guide_steps)  # Eq. 2-6
        with clock("control"):
            sel = inputs.selection
            k, wp, turn = self.execution.waypoint(out.positions_m, target.direction, sel.deviated,
                                                  self.waypoint_index, ahead=inputs.in_flight, narrow=sel.narrow)
            v, w = pd_control(wp, dt=inputs.dt, max_v=self.max_v, max_w=self.max_w)
            if turn:
                v, w = 0.0, math.copysign(self.max_w, wp[1])
            movers = None if inputs.bev is None else inputs.bev.movers_xy
            caution = inputs.bev is not None and self.execution.cautious(inputs.bev.hidden_xy)
            log = {} if self.execution.caution_v is None else {"caution": bool(caution)}
            if self.execution.yields(inputs.selection.fallback, movers):
                v, w = 0.0, 0.0  # wait for the person to pass (execution.yield_m)
            elif caution:
                v = min(v, self.execution.caution_v)  # slow beside what may walk out of view
            if self.execution.look_around:
                if self._look is None:
                    self._look = self.execution.look_steps(self.max_w, inputs.dt)
                log["look_around"] = self._look > 0
                if self._look > 0:  # the first turn on the spot: see beside and behind the start
                    self._look -= 1
                    v, w = 0.0, self.max_w
        return Command(v, w, int(k), wp, out.positions_m, log=log)


class LocalPlannerControl:
    """A classical local planner's ``plan(pose, active, d_hat, bev, dt)`` drives (its own (v, w));
    the waypoint shown is its plan's point at the policy's waypoint index."""

    def __init__(self, planner, waypoint_index: int = 2) -> None:
        self.planner, self.waypoint_index = planner, int(waypoint_index)

    def reset(self, seed: int) -> None:
        self.planner.reset(int(seed))

    def act(self, inputs: ControlInputs, clock: "StageClock") -> Command:
        with clock("local_plan"):
            out = self.planner.plan(inputs.pose, inputs.active, inputs.d_hat, inputs.bev, inputs.dt)
        wp = out.plan_xy[min(self.waypoint_index, len(out.plan_xy) - 1)]
        return Command(out.v, out.w, 0, wp, out.positions_m,
                       log={"rollouts": np.round(out.positions_m, 2).tolist()})
