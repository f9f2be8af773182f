"""The robot's geometry comes from conf/robot: the planner, the replanner and the BEV take its
radius (no 0.17 default anywhere in their signatures), the configs interpolate ``${robot.radius}``
for every robot of conf/robot, and the default RobotSpec (what the data generators and the policy
eval drive when given no robot) is conf/robot's TurtleBot 4."""

from __future__ import annotations

import inspect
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
