"""Perception: the onboard depth frame to the BEV traversability grid a method acts on (§3.3.2).

One interface, :class:`Perception`, three parts the factory composes from a method's needs:
:class:`NoPerception` (a method whose selector, controller and replanner read no BEV: NoMaD,
NaviDiffusor, ODG w/o collision avoidance; the frame is not back-projected at all),
:class:`PerFrameBev` (the paper: the BEV of this frame alone) and :class:`BevWithMemory` (beyond
the paper: this frame's BEV plus past frames registered by odometry,
:class:`~odg.mapping.obstacle_memory.ObstacleMemory`).
"""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np

from odg.mapping.bev import BEVGrid, traversability_bev
from odg.mapping.grid import OccupancyGrid
from odg.mapping.obstacle_memory import ObstacleMemory


class Perception(Protocol):
    """``reset(start_pose, grid)`` once per episode (``grid``: the overhead map M);
    ``update(depth_frame, pose, t_s)`` once per control cycle -> the BEV the other stages read,
    or None for a method that reads none."""

    def reset(self, start_pose: np.ndarray, grid: OccupancyGrid | None = None) -> None:
        ...

    def update(self, depth, pose: np.ndarray, t_s: float) -> BEVGrid | None:
        ...


class NoPerception:
    """No BEV (the method's stages read none): the depth frame is not processed."""

    def reset(self, start_pose: np.ndarray, grid: OccupancyGrid | None = None) -> None:
        pass

    def update(self, depth, pose: np.ndarray, t_s: float) -> None:
        return None


class PerFrameBev:
    """The paper's per-frame BEV (§3.3.2): ``bev(depth, intrinsics, calibration, robot_radius)``
    of the newest onboard frame (``depth``: an :class:`odg.sim.world.DepthFrame`)."""

    def __init__(self, robot_radius: float, bev: Callable = traversability_bev) -> None:
        self.bev, self.robot_radius = bev, float(robot_radius)

    def reset(self, start_pose: np.ndarray, grid: OccupancyGrid | None = None) -> None:
        pass

    def update(self, depth, pose: np.ndarray, t_s: float) -> BEVGrid:
        return self.bev(depth.depth, depth.intrinsics, depth.calibration, robot_radius=self.robot_radius)


class BevWithMemory(PerFrameBev):
    """The per-frame BEV with the obstacles of past frames, registered by odometry, written in."""

    def __init__(self, robot_radius: float, memory: ObstacleMemory, bev: Callable = traversability_bev) -> None:
        super().__init__(robot_radius, bev)
        self.memory = memory

    def reset(self, start_pose: np.ndarray, grid: OccupancyGrid | None = None) -> None:
        self.memory.reset(start_pose)
        self.memory.set_map(grid)

    def update(self, depth, pose: np.ndarray, t_s: float) -> BEVGrid:
        return self.memory.update(super().update(depth, pose, t_s), pose, t_s, self.robot_radius)
