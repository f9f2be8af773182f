"""The robot's geometry comes from conf/robot: the planner, the replanner and the BEV take its
radius (no 0.17 default anywhere in their signatures), the configs interpolate ``${robot.radius}``
for every robot of conf/robot, and the default RobotSpec (what the data generators and the policy
eval drive when given no robot) is conf/robot's TurtleBot 4."""

from __future__ import annotations

import inspect
import math
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate
from omegaconf import OmegaConf

import odg.config  # noqa: F401  (resolvers)
from odg.eval.capture import StreamCapture
from odg.mapping.bev import traversability_bev
from odg.planning.global_planner import inflated_costmap, plan_path
from odg.planning.replan import OnboardReplanner
from odg.sim.world import RobotSpec

CONF = Path(__file__).resolve().parents[1] / "conf"
ROBOTS = sorted(p.stem for p in (CONF / "robot").glob("*.yaml"))


@pytest.mark.parametrize("fn", [plan_path, inflated_costmap, traversability_bev, OnboardReplanner, StreamCapture])
def test_the_robot_radius_is_a_required_argument(fn):
    assert inspect.signature(fn).parameters["robot_radius"].default is inspect.Parameter.empty


def test_the_default_robot_spec_is_conf_robots_turtlebot4():
    assert instantiate(OmegaConf.load(CONF / "robot" / "turtlebot4.yaml")) == RobotSpec()


@pytest.mark.parametrize("robot", ROBOTS)
def test_planner_and_replanner_take_the_robots_radius(robot):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=["method=odg_replan", f"robot={robot}"])
    assert cfg.planner.robot_radius == cfg.replanner.robot_radius == cfg.robot.radius
    assert instantiate(cfg.robot).radius == cfg.robot.radius


JACKAL_BOX = CONF / "robot" / "jackal_box.yaml"


def test_a_footprint_makes_the_simulated_body_that_box_and_the_radius_stays_the_planning_disc():
    spec = instantiate(OmegaConf.load(JACKAL_BOX))
    assert spec.footprint == (0.508, 0.430) and hash(spec)  # a tuple, not Hydra's ListConfig
    from odg.sim.layout import parse_layout
    from odg.sim.world import World

    # a 0.15 m cylinder (BARN's) whose surface is 0.24 m from the robot's centre along +y
    room = {"name": "box_room", "room": {"size": [3.0, 3.0], "wall_height": 1.0},
            "post_map_obstacles": {"fixed": [{"kind": "bin", "center": [1.5, 1.5 + 0.24 + 0.075],
                                              "radius": 0.075, "height": 0.5}]},
            "paths": [{"start": [0.5, 0.5, 0], "goal": [2.5, 2.5]}]}
    layout = parse_layout(room, "test")
    clearance = {}
    for yaw_deg in (0.0, 90.0):  # facing +x: the cylinder is beside the box; facing +y: ahead of it
        with World(layout, robot=spec) as world:
            world.spawn_robot(1.5, 1.5, math.radians(yaw_deg))
            world.add_post_map_obstacles(list(layout.post_map_obstacles.fixed))
            shape = world.bc.getCollisionShapeData(world.robot_id, -1)[0]
            assert shape[2] == world.bc.GEOM_BOX
            assert shape[3][:2] == pytest.approx((0.508, 0.430))  # full extents
            clearance[yaw_deg] = float(world.post_map_clearance()[0])
    # the box reaches 0.215 m sideways and 0.254 m ahead; the 0.25 m disc would say 0.24 - 0.25 < 0
    assert clearance[0.0] == pytest.approx(0.24 - 0.215, abs=2e-3)
    assert clearance[90.0] == pytest.approx(0.24 - 0.254, abs=2e-3)


def test_robots_without_a_footprint_keep_their_cylinder():
    assert RobotSpec().footprint is None
    for name in ROBOTS:
        spec = instantiate(OmegaConf.load(CONF / "robot" / f"{name}.yaml"))
        assert (spec.footprint is None) == (name != "jackal_box")
