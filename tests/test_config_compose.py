"""Every config option composes; the method table of docs/architecture.md §6 holds; parts instantiate."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import odg.config  # noqa: F401  (resolvers)
from odg.factory import build_parts

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
GROUPS = ("env", "method", "guidance", "selector", "replanner", "execution", "memory", "local_planner", "policy",
          "robot", "camera", "mapper", "planner", "segmenter", "logger", "episode")

TRAV = "odg.selection.traversability.TraversabilitySelector"
PASS = "odg.selection.passthrough.PassThroughSelector"
DIRECTION = "odg.guidance.direction.DirectionGuidance"
#: method -> (guidance, selector, (executed sample, heading) of conf/execution)
METHODS = {
    "nomad": ("odg.guidance.base.NoGuidance", PASS, ("first", "sample")),
    "navidiffusor": ("odg.guidance.goal.GoalGuidance", PASS, ("first", "sample")),
    "odg_noca": (DIRECTION, PASS, ("first", "sample")),
    "odg_full": (DIRECTION, TRAV, ("aligned", "selected")),  # d̂_trav to guidance and controller (§3.3.2)
    "odg_full_guidance_only": (DIRECTION, TRAV, ("first", "sample")),  # the earlier reading of §3.3.2
    "odg_replan": (DIRECTION, TRAV, ("aligned", "selected")),  # odg_full + replanning (beyond the paper)
    "odg_plus": (DIRECTION, "odg.selection.graded.GradedTraversabilitySelector", ("aligned", "selected")),
    "odg_plus_geo": (DIRECTION, "odg.selection.geodesic.GeodesicSelector", ("aligned", "selected")),
    "odg_safe": (DIRECTION, "odg.selection.geodesic.GeodesicSelector", ("aligned", "selected")),  # docs/safety.md
    "odg_people": (DIRECTION, "odg.selection.geodesic.GeodesicSelector", ("aligned", "selected")),  # docs/safety.md
    "odg_people_ahead": (DIRECTION, "odg.selection.geodesic.GeodesicSelector", ("aligned", "selected")),  # docs/safety.md
    "mppi": ("odg.guidance.base.NoGuidance", PASS, ("first", "sample")),  # + local_planner=mppi: no policy
}


def _compose(*overrides, **kw):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides), **kw)


def _options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


ALL_OPTIONS = [(g, o) for g in GROUPS for o in _options(g)]


def test_every_group_has_options():
    for g in GROUPS:
        assert _options(g), f"conf/{g} has no option"
    assert set(_options("method")) == set(METHODS)


@pytest.mark.parametrize("group,option", ALL_OPTIONS, ids=[f"{g}={o}" for g, o in ALL_OPTIONS])
def test_option_composes(group, option):
    cfg = _compose(f"{group}={option}")
    assert group in cfg
    if group == "method":
        assert cfg.method.name == option
    elif group == "env":  # a generated env names its layout by seed (procgen -> procgen_0)
        assert cfg.env.name == option or cfg.env.name.startswith(option + "_")
    elif group == "policy":
        assert cfg.policy.name == option
    # every interpolation resolves (a deliberately missing checkpoint is filled in first)
    if OmegaConf.is_missing(cfg.policy, "checkpoint"):
        cfg.policy.checkpoint = "/dev/null"
    OmegaConf.resolve(cfg)
    assert not OmegaConf.missing_keys(cfg)


@pytest.mark.parametrize("sweep", sorted(p.stem for p in (CONF / "sweep").glob("*.yaml")))
def test_sweep_composes(sweep):
    cfg = _compose(f"+sweep={sweep}")
    assert cfg.method.name in METHODS


@pytest.mark.parametrize("method", sorted(METHODS))
def test_method_table_and_parts(method):
    cfg = _compose(f"method={method}")
    g, s, (sample, heading) = METHODS[method]
    assert cfg.guidance._target_ == g
    assert cfg.selector._target_ == s
    assert (cfg.execution.sample, cfg.execution.heading) == (sample, heading)
    parts = build_parts(cfg)
    assert f"{type(parts.guidance).__module__}.{type(parts.guidance).__name__}" == g
    assert f"{type(parts.selector).__module__}.{type(parts.selector).__name__}" == s
    assert parts.layout.name == "noobs"
    assert callable(parts.planner) and callable(parts.segmenter) and callable(parts.mapper)
    assert parts.robot.radius == pytest.approx(cfg.robot.radius)
    assert parts.planner.keywords["robot_radius"] == pytest.approx(cfg.robot.radius)


def test_cli_style_override_applies():
    cfg = _compose("method=odg_full", "guidance.weight=0.1")
    assert cfg.guidance.weight == pytest.approx(0.1)
    assert build_parts(cfg).guidance.weight == pytest.approx(0.1)
    cfg = _compose("method=navidiffusor", "guidance.weight=0.1")
    assert cfg.guidance._target_ == METHODS["navidiffusor"][0]
    assert build_parts(cfg).guidance.weight == pytest.approx(0.1)


def test_randobs_inherits_noobs():
    a = _compose("env=noobs").env
    b = _compose("env=randobs").env
    assert b.name == "randobs"
    assert OmegaConf.to_container(a.furniture) == OmegaConf.to_container(b.furniture)
    assert OmegaConf.to_container(a.paths) == OmegaConf.to_container(b.paths)
    assert b.post_map_obstacles.random.count > 0


@pytest.mark.parametrize("option,engine,autograd", [("fast", "fast", False), ("exact", "exact", True), ("portable", "fast", False)])
def test_numerics_preset_sets_engine_and_gradient(option, engine, autograd):
    for method in ("nomad", "odg_full", "navidiffusor"):
        cfg = _compose(f"method={method}", f"numerics={option}")
        assert cfg.policy.engine == engine and cfg.guidance.autograd is autograd
