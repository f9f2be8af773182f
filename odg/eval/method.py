"""A method (paper §4.1.3 and the rows beyond it) as one object composed of its stages.

:class:`Method` holds one part per stage of the control loop (docs/architecture.md §9):
perception (onboard depth -> BEV), selector (Eq. 7), controller (guided policy + execution + PD,
or a local planner), replanner, and the localizer (dead reckoning, the paper's; or the pose
matched against M). :func:`compose_method` is the one composition rule: the
method gets a perception stage only when one of its stages reads the BEV, and the memory (if
any) goes into it. The factory calls it with the parts built from the config; tests call it with
their doubles.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from odg.control.controller import Controller, GuidedPolicy, LocalPlannerControl
from odg.control.execution import Execution
from odg.guidance.base import CostGuidance
from odg.mapping.bev import traversability_bev
from odg.mapping.map_localization import DeadReckoning, Localizer
from odg.mapping.obstacle_memory import ObstacleMemory
from odg.mapping.perception import BevWithMemory, NoPerception, PerFrameBev, Perception
from odg.planning.replan import NoReplanner, Replanner
from odg.selection.base import Selector
from odg.sim.world import RobotSpec


@dataclass
class Method:
    perception: Perception
    selector: Selector
    controller: Controller
    replanner: Replanner
    localizer: Localizer = field(default_factory=DeadReckoning)  # or a MapLocalizer (beyond the paper)


def compose_method(
    selector: Selector,
    *,
    robot: RobotSpec = RobotSpec(),
    policy=None,
    guidance: CostGuidance | None = None,
    execution: Execution = Execution(),
    local_planner=None,
    replanner: Replanner | None = None,
    memory: ObstacleMemory | None = None,
    bev: Callable = traversability_bev,
    waypoint_index: int = 2,
    localizer: Localizer | None = None,
) -> Method:
    """The method of these parts: a ``local_planner`` drives if given (no policy), else ``policy``
    sampled with ``guidance``; BEV perception (with ``memory``, if given) exists only when the
    selector, the local planner or the replanner reads it."""
    replanner = NoReplanner() if replanner is None else replanner
    if local_planner is not None:
        controller: Controller = LocalPlannerControl(local_planner, waypoint_index)
    else:
        if policy is None or guidance is None:
            raise ValueError("compose_method: a policy-driven method needs a policy and a guidance")
        controller = GuidedPolicy(policy, guidance, execution, max_v=robot.max_v, max_w=robot.max_w,
                                  waypoint_index=waypoint_index)
    reads_bev = selector.needs_bev or local_planner is not None or replanner.needs_bev
    if not reads_bev:
        perception: Perception = NoPerception()
    elif memory is not None:
        perception = BevWithMemory(robot.radius, memory, bev)
    else:
        perception = PerFrameBev(robot.radius, bev)
    return Method(perception, selector, controller, replanner, DeadReckoning() if localizer is None else localizer)
