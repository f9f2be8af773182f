"""Training data for the sim NoMaD checkpoint: trajectories rendered in procedural offices.

A robot drives chains of planned paths between random free points of a generated office
(:mod:`odg.sim.procgen`, never the evaluation layouts) with a pure-pursuit follower whose
look-ahead, speed and heading noise vary per trajectory (so the data holds smooth turns, wiggles
and straight runs, as teleoperated NoMaD data does), at the policy rate (4 Hz). Each step stores
the onboard RGB frame, already resized to the policy's 96x96, and the true pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from odg.planning.global_planner import inflated_costmap, plan_path
from odg.policy.preprocess import resize_unit
from odg.sim.groundtruth import scene_grid
from odg.sim.procgen import generate_office
from odg.sim.world import OnboardCameraSpec, RobotSpec, World


@dataclass(frozen=True)
class DataGenConfig:
    rate_hz: float = 4.0
    max_steps_per_traj: int = 240
    trajs_per_room: int = 2
    min_goal_dist: float = 2.0
    clearance: float = 0.3  # free points at least this far from obstacles


def resize_frame(rgb: np.ndarray) -> np.ndarray:
    """HxWx3 uint8 -> 96x96x3 uint8 with the deployment resize (bicubic, antialiased)."""
    x = torch.from_numpy(np.ascontiguousarray(rgb)).permute(2, 0, 1)[None].float() / 255.0
    return (resize_unit(x)[0].permute(1, 2, 0).numpy() * 255.0 + 0.5).astype(np.uint8)


def sample_free_cell(mask: np.ndarray, origin, res: float, rng: np.random.Generator) -> np.ndarray | None:
    """World xy of the centre of a cell drawn uniformly from ``mask`` (None if it has none)."""
    rows, cols = np.nonzero(mask)
    if not len(rows):
        return None
    i = int(rng.integers(len(rows)))
    return np.array([origin[0] + (cols[i] + 0.5) * res, origin[1] + (rows[i] + 0.5) * res])


def cell_of(xy, origin, res: float) -> tuple[int, int]:
    """(row, col) of world ``xy`` on a raster with corner ``origin`` and cell size ``res``."""
    return int((xy[1] - origin[1]) / res), int((xy[0] - origin[0]) / res)


def clearance_at(clear: np.ndarray, xy, origin, res: float) -> float:
    """The clearance raster's value at world ``xy`` (0 off the raster)."""
    r, c = cell_of(xy, origin, res)
    if not (0 <= r < clear.shape[0] and 0 <= c < clear.shape[1]):
        return 0.0
    return float(clear[r, c])


def integrate_unicycle(pose: np.ndarray, v: float, w: float, dt: float, substeps: int) -> np.ndarray:
    """Unicycle pose (x, y, yaw) after ``dt`` s of (v, w), in ``substeps`` Euler steps."""
    p = pose.copy()
    for _ in range(substeps):
        p[0] += v * math.cos(p[2]) * dt / substeps
        p[1] += v * math.sin(p[2]) * dt / substeps
        p[2] = (p[2] + w * dt / substeps + math.pi) % (2 * math.pi) - math.pi
    return p


def _sample_free(clear: np.ndarray, origin, res: float, rng: np.random.Generator, min_clear: float):
    xy = sample_free_cell(clear >= min_clear, origin, res, rng)
    if xy is None:
        raise ValueError(f"no cell with clearance >= {min_clear} m")
    return xy


def record_room(seed: int, cfg: DataGenConfig = DataGenConfig(), split: str = "train",
                robot: RobotSpec = RobotSpec()) -> dict[str, np.ndarray]:
    """Frames (N, 96, 96, 3) uint8, poses (N, 3) and trajectory ids (N,) of one room, driven by
    ``robot`` (its radius inflates the plans; default: the TurtleBot 4 of ``conf/robot``)."""
    rng = np.random.default_rng(seed)
    layout = generate_office(seed, split=split)
    grid = scene_grid(layout)
    cm = inflated_costmap(grid, robot_radius=robot.radius)
    clear = cm.clearance_m
    res, origin = grid.resolution, grid.origin_xy
    frames, poses, tids = [], [], []
    dt = 1.0 / cfg.rate_hz
    with World(layout, randomize_colors=rng, onboard=OnboardCameraSpec(), robot=robot) as world:
        world.spawn_robot(1.0, 1.0, 0.0)
        for t in range(cfg.trajs_per_room):
            pose = np.array([*_sample_free(clear, origin, res, rng, cfg.clearance), rng.uniform(-np.pi, np.pi)])
            lookahead = rng.uniform(0.35, 0.9)
            speed = rng.uniform(0.6, 1.0) * robot.max_v
            gain = rng.uniform(1.5, 3.0)
            noise_sigma = rng.uniform(0.0, 0.6)
            ou = 0.0
            path = None
            steps = 0
            while steps < cfg.max_steps_per_traj:
                if path is None or np.linalg.norm(path[-1] - pose[:2]) < 0.3:
                    for _ in range(20):
                        goal = _sample_free(clear, origin, res, rng, cfg.clearance)
                        if np.linalg.norm(goal - pose[:2]) < cfg.min_goal_dist:
                            continue
                        try:
                            path = plan_path(grid, pose[:2], goal, robot_radius=robot.radius).points
                            break
                        except Exception:  # unreachable pair: draw another
                            continue
                    else:
                        break
                world.set_pose(*pose)
                frames.append(resize_frame(world.onboard_frame().rgb))
                poses.append(pose.copy())
                tids.append(seed * 100 + t)
                steps += 1
                # pure pursuit on the look-ahead point
                d = np.linalg.norm(path - pose[:2], axis=1)
                i = int(np.argmin(d))
                s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(path[i:], axis=0), axis=1))])
                j = i + int(np.searchsorted(s, lookahead))
                target = path[min(j, len(path) - 1)]
                err = math.atan2(target[1] - pose[1], target[0] - pose[0]) - pose[2]
                err = (err + math.pi) % (2 * math.pi) - math.pi
                ou = 0.7 * ou + noise_sigma * rng.normal()
                w = float(np.clip(gain * err + ou, -robot.max_w, robot.max_w))
                v = speed * max(0.0, math.cos(err)) ** 2 if abs(err) < math.pi / 2 else 0.0
                pose = integrate_unicycle(pose, v, w, dt, 5)
                if clearance_at(clear, pose, origin, res) < robot.radius + 0.02:
                    break  # would touch something (or leave the room): end this trajectory here
    return {
        "frames": np.stack(frames) if frames else np.zeros((0, 96, 96, 3), np.uint8),
        "poses": np.asarray(poses, dtype=np.float32).reshape(-1, 3),
        "traj_ids": np.asarray(tids, dtype=np.int64),
    }
