"""BARN (odg/sim/gazebo_world.py, env=barn / barn_unmapped, episode=barn, robot=jackal): the Gazebo
importer against the committed data, its error lines, the course geometry, the score and the rules."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import odg.config  # noqa: F401  (resolvers)
from odg.errors import LayoutError, OdgError
from odg.eval.metrics import barn_clock_s, barn_score
from odg.sim import gazebo_world as G
from odg.sim.layout import layout_from_cfg

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
WORLD_0 = ROOT / "odg" / "worlds" / "barn" / "world_0.world"


def _cfg(*overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides), return_hydra_config=False)


# ------------------------------------------------------------------------------------- importer


def test_importer_matches_the_committed_centres_exactly():
    shapes = G.read_world(WORLD_0)
    npz = G.barn_centres(0)
    assert len(shapes) == len(npz) == 209  # the ground plane and the sun are skipped
    xy = np.array([s.xy for s in shapes])
    assert np.array_equal(xy.astype(np.float32), npz.astype(np.float32))  # same cylinders, same order
    assert {(s.kind, s.radius, s.z_min, s.z_max) for s in shapes} == {("cylinder", 0.075, -0.5, 0.5)}
    # the imported course equals the one built from the npz (world file: no reference path)
    a = G.barn_layout(world=0)
    b = G.barn_layout(world=0, world_file=str(WORLD_0))
    assert a.furniture == b.furniture and a.paths == b.paths
    assert a.benchmark.reference_path is not None and b.benchmark.reference_path is None
    assert {(o.kind, o.radius, o.height) for o in a.furniture} == {("bin", 0.075, 0.5)}


def _world(body: str, state: str = "") -> str:
    return f"""<?xml version='1.0'?>
<sdf version='1.6'><world name='default'>
  <model name='ground_plane'><static>1</static><link name='link'><collision name='c'>
    <geometry><plane><normal>0 0 1</normal><size>100 100</size></plane></geometry></collision></link></model>
  {body}
  {state}
</world></sdf>"""


def _cyl(name="unit_cylinder_12", pose="-1 2 0 0 0 0", static="1", geom="<cylinder><radius>0.075</radius><length>1</length></cylinder>",
         extra=""):
    return (f"<model name='{name}'><static>{static}</static><pose frame=''>{pose}</pose>{extra}<link name='link'>"
            f"<collision name='collision'><geometry>{geom}</geometry></collision></link></model>")


def test_nested_poses_and_boxes(tmp_path):
    box = ("<model name='crate'><static>true</static><pose>1 0 0 0 0 1.5707963267948966</pose>"
           "<link name='link'><pose>1 0 0 0 0 0</pose><collision name='c'><pose>0 0 0.25 0 0 0</pose>"
           "<geometry><box><size>0.4 0.2 0.5</size></box></geometry></collision></link></model>")
    shapes = G.parse_world(_world(box + _cyl()), source="w.world")
    crate, cyl = shapes
    assert crate.kind == "box" and crate.xy == pytest.approx((1.0, 1.0)) and crate.size == (0.4, 0.2)
    assert crate.yaw_deg == pytest.approx(90.0) and (crate.z_min, crate.z_max) == pytest.approx((0.0, 0.5))
    assert cyl.xy == (-1.0, 2.0) and cyl.radius == 0.075


@pytest.mark.parametrize("body, expected", [
    (_cyl(pose="1 2 0 0 0"), "w.world: model 'unit_cylinder_12': <pose> has 5 numbers, need 6"),
    (_cyl(pose="1 2 x 0 0 0"), "w.world: model 'unit_cylinder_12': <pose> '1 2 x 0 0 0' is not 6 numbers"),
    (_cyl(pose="1 2 0 0.3 0 0"), "w.world: model 'unit_cylinder_12': <pose> is tilted (roll 0.3, pitch 0)"),
    (_cyl(static="0"), "w.world: model 'unit_cylinder_12': is not static"),
    (_cyl(geom="<mesh><uri>x.dae</uri></mesh>"),
     "w.world: model 'unit_cylinder_12' link 'link' collision 'collision': <mesh> geometry is not supported"),
    (_cyl(geom="<cylinder><length>1</length></cylinder>"),
     "w.world: model 'unit_cylinder_12' link 'link' collision 'collision': <cylinder> has no <radius>"),
    (_cyl(geom="<cylinder><radius>-1</radius><length>1</length></cylinder>"), "<radius> must be > 0, got -1"),
    (_cyl(pose="0 0 2 0 0 0"), "floats 1.500 m above the ground"),
    ("<include><uri>model://jackal</uri></include>", "w.world: <include> 'model://jackal': cannot be resolved"),
])
def test_unreadable_elements_are_one_line(body, expected):
    with pytest.raises(G.WorldFileError) as e:
        G.parse_world(_world(body), source="w.world")
    msg = str(e.value)
    assert "\n" not in msg and expected in msg, msg
    assert msg.startswith("w.world: ") and isinstance(e.value, OdgError)


def test_malformed_xml_missing_file_and_state_mismatch(tmp_path):
    bad = tmp_path / "world_3.world"
    bad.write_text(_world(_cyl())[:-20])
    with pytest.raises(G.WorldFileError, match=r"^world_3\.world: not valid XML \(.* at line \d+, column \d+\)$"):
        G.read_world(bad)
    with pytest.raises(G.WorldFileError, match="world file not found"):
        G.read_world(tmp_path / "nope.world")
    state = "<state world_name='default'><model name='unit_cylinder_12'><pose>-1 2.5 0 0 0 0</pose></model></state>"
    with pytest.raises(G.WorldFileError, match=r"model 'unit_cylinder_12': its <state> pose \(-1 2.5 0 0\) differs"):
        G.parse_world(_world(_cyl(), state), source="w.world")
    ok = "<state world_name='default'><model name='unit_cylinder_12'><pose>-1 2 0 0 0 0</pose></model></state>"
    assert len(G.parse_world(_world(_cyl(), ok))) == 1


def test_world_file_env_and_its_number(tmp_path):
    cfg = _cfg("env=barn", f"env.world_file={WORLD_0}")
    layout = layout_from_cfg(cfg.env)
    assert layout.name == "barn_0" and len(layout.furniture) == 209 and layout.benchmark.reference_path is None
    other = tmp_path / "world_260.world"
    other.write_bytes(WORLD_0.read_bytes())
    with pytest.raises(LayoutError, match=r"world_260\.world: env\.world=0 but the file is world 260; set env\.world=260"):
        layout_from_cfg(_cfg("env=barn", f"env.world_file={other}").env)
    assert layout_from_cfg(_cfg("env=barn", f"env.world_file={other}", "env.world=260").env).name == "barn_260"
    with pytest.raises(LayoutError, match=r"world: expected an integer in 0\.\.249"):
        layout_from_cfg(_cfg("env=barn", "env.world=250").env)


# ------------------------------------------------------------------------------------- the course


def test_course_geometry_and_variants():
    mapped = layout_from_cfg(_cfg("env=barn", "env.world=123").env)
    unmapped = layout_from_cfg(_cfg("env=barn_unmapped", "env.world=123").env)
    assert mapped.name == "barn_123" and unmapped.name == "barn_unmapped_123"
    p = mapped.path(1)
    assert p.start == (3.25, 3.0, 90.0) and p.goal == (3.25, 13.0)  # (-2.25, 3) and (-2.25, 13) + (5.5, 0)
    assert mapped.room.size == (6.5, 14.5) and len(mapped.overhead_cameras) == 3
    assert {(c.height, c.hfov_deg) for c in mapped.overhead_cameras} == {(3.5, 110.0)}
    xy = np.array([o.center for o in mapped.furniture])
    assert xy[:, 0].min() == pytest.approx(1.075) and xy[:, 0].max() == pytest.approx(5.425)  # field x 1.0..5.5
    assert xy[:, 1].max() == pytest.approx(9.525) and 9.525 < p.goal[1]  # the walls end below the goal: open top
    assert len(mapped.furniture) == 287 and not mapped.post_map_obstacles.fixed
    walls, field = unmapped.furniture, unmapped.post_map_obstacles.fixed
    assert len(walls) == 156 and len(field) == 287 - 156  # columns 0, 29 (64 each) and row 0 (28 more)
    assert unmapped.post_map_obstacles.mass == 0.0 and unmapped.post_map_obstacles.random.count == 0
    assert set(walls) | set(field) == set(mapped.furniture)
    # the benchmark's reference path: cells -> Gazebo (0.15 x - 4.575, 0.15 y + 5.075), start and goal added
    ref = G.barn_reference_path(0)
    assert ref[0].tolist() == [-2.25, 3.0] and ref[-1].tolist() == [-2.25, 13.0]
    assert ref[1] == pytest.approx([0.15 * 26 - 4.575, 5.075])
    assert G.polyline_length(ref) == pytest.approx(13.5923, abs=1e-4)


def test_overhead_rig_sees_the_course():
    from odg.eval.episode import build_map
    from odg.mapping.grid import UNKNOWN
    from odg.planning.global_planner import plan_path
    from odg.sim.world import World

    layout = G.barn_layout(**{k: v for k, v in _generator("barn", 0).items()})
    with World(layout) as w:
        _, grid = build_map(w)
    g = grid.grid
    xs = grid.origin_xy[0] + (np.arange(g.shape[1]) + 0.5) * grid.resolution
    inside = (xs > 1.0) & (xs < 5.5)  # between the side walls, the whole length of the room
    assert (g[:, inside] == UNKNOWN).mean() < 0.01
    p = layout.path(1)
    assert plan_path(grid, p.start[:2], p.goal, robot_radius=0.32).length_m > 10.0


def _generator(env: str, world: int) -> dict:
    from omegaconf import OmegaConf

    node = OmegaConf.to_container(_cfg(f"env={env}", f"env.world={world}").env, resolve=True)["generator"]
    node.pop("_target_")
    return node


def test_configs_compose_and_validate():
    from odg.eval.episode import EpisodeSettings
    from odg.schema import validate_config
    from odg.sim.world import RobotSpec

    for ov in (["env=barn", "episode=barn"], ["env=barn_unmapped", "robot=jackal", "episode=barn"],
               ["env=barn", "method=mppi", "robot=jackal"]):
        validate_config(_cfg(*ov))
    cfg = _cfg("env=barn", "robot=jackal", "episode=barn")
    from hydra.utils import instantiate

    robot = instantiate(cfg.robot)
    assert isinstance(robot, RobotSpec) and (robot.radius, robot.max_v, robot.max_w) == (0.32, 0.31, 1.9)
    assert math.hypot(0.508, 0.430) / 2 - robot.radius < 0.014  # corners at most 1.3 cm outside the disc
    assert cfg.planner.robot_radius == 0.32
    from omegaconf import OmegaConf

    ep = OmegaConf.to_container(cfg.episode, resolve=True)
    ep.pop("odometry_noise")
    s = EpisodeSettings(**ep)
    assert (s.end_on_collision, s.success_radius, s.stop_radius, s.time_budget_s) == (True, 1.0, 1.0, 100.0)
    assert EpisodeSettings().end_on_collision is False  # the paper's rules stay the default


def test_data_ships_with_the_package():
    import tomllib

    pkg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["odg"]
    assert "worlds/barn/*" in pkg
    d = ROOT / "odg" / "worlds" / "barn"
    assert {"LICENSE", "README.md", "barn_worlds_0_249.npz", "world_0.world"} <= {p.name for p in d.iterdir()}
    assert "MIT License" in (d / "LICENSE").read_text()
    assert "shared" not in Path(G.__file__).read_text()  # nothing reads ../shared at run time


# ------------------------------------------------------------------------------------- score and rules


def test_barn_score_formula():
    assert barn_score(True, 5.0, 5.0) == 0.5  # faster than 2 t_opt: clipped, the best score
    assert barn_score(True, 20.0, 5.0) == 0.25
    assert barn_score(True, 30.0, 5.0) == pytest.approx(1 / 6)
    assert barn_score(True, 99.0, 5.0) == 0.125  # slower than 8 t_opt: 1/8
    assert barn_score(False, 20.0, 5.0) == 0.0
    with pytest.raises(ValueError):
        barn_score(True, 1.0, 0.0)
    # the clock starts when the robot is first 0.1 m from the start
    traj = np.array([[0, 0], [0, 0.05], [0, 0.1], [0, 0.4], [0, 0.7]])
    assert barn_clock_s(traj, 0.25) == 0.5
    assert barn_clock_s(np.zeros((5, 2)), 0.25) == 1.0


def test_record_fields_on_a_barn_course():
    from odg.eval.metrics import EpisodeMetrics
    from odg.eval.report import barn_fields

    layout = G.barn_layout(world=0)
    scene = SimpleNamespace(layout=layout, shortest_path_m=11.0, world=SimpleNamespace(robot_spec=SimpleNamespace(max_v=0.5)))
    traj = np.stack([np.full(201, 3.25), 3.0 + np.linspace(0, 9.5, 201), np.zeros(201)], 1)
    m = EpisodeMetrics(True, 0.5, False, 0, 1.0, 9.5, 9.2)
    res = SimpleNamespace(metrics=m, sim_time_s=50.0, steps=200, trajectory=traj, time_budget_s=100.0)
    cfg = _cfg("env=barn", "episode=barn")
    f = barn_fields(cfg, scene, res)
    ell = G.polyline_length(G.barn_reference_path(0))
    t = barn_clock_s(traj[:, :2], 0.25)
    assert t == (200 - 3) * 0.25  # 0.0475 m per step: 0.1 m from the start first at row 3
    assert f["barn_score"] == pytest.approx(barn_score(True, t, ell / 0.5))
    assert f["barn"]["path_length_source"] == "benchmark reference path" and f["barn"]["v_max_mps"] == 0.5
    assert f["barn"]["score_benchmark_speed"] == pytest.approx(barn_score(True, t, ell / 2.0))
    collided = SimpleNamespace(**{**vars(res), "metrics": EpisodeMetrics(True, 0.5, True, 1, 1.0, 9.5, 9.2)})
    assert barn_fields(cfg, scene, collided)["barn_score"] == 0.0  # BARN: a collision is no success
    assert barn_fields(_cfg("env=barn"), scene, res)["barn_score"] is None  # the paper's rules: not scored
    wf = SimpleNamespace(**{**vars(scene), "layout": G.barn_layout(world=0, world_file=str(WORLD_0))})
    assert barn_fields(cfg, wf, res)["barn"]["path_length_m"] == 11.0  # no reference path: the true shortest
    assert barn_fields(cfg, SimpleNamespace(**{**vars(scene), "layout": SimpleNamespace(benchmark=None)}), res) == {}


COLLIDE_ENV = """\
name: barn_rules_tiny
room: {size: [3.0, 2.4], wall_height: 1.0}
furniture: []
post_map_obstacles:
  mass: 0.0
  # low (0.12 m), immovable and 0.13 m in front of the robot's body: under the onboard camera's view
  fixed: [{kind: box, center: [0.85, 1.4], size: [0.1, 0.5], height: 0.12}]
  random: {count: 0}
paths:
  - {start: [0.5, 1.4, 0], goal: [2.5, 1.4]}
"""


def test_episode_barn_ends_the_run_at_the_first_collision(tmp_path):
    import run as run_module

    conf = tmp_path / "conf"
    (conf / "env").mkdir(parents=True)
    (conf / "env" / "barn_rules_tiny.yaml").write_text(COLLIDE_ENV)
    base = [f"hydra.searchpath=[file://{conf}]", "env=barn_rules_tiny", "method=mppi", "plot=false"]
    paper = run_module.run(_cfg(*base, "episode.time_budget_s=3"), tmp_path / "paper")
    barn = run_module.run(_cfg(*base, "episode=barn", "episode.time_budget_s=3"), tmp_path / "barn")
    assert paper["collided"] and barn["collided"] and barn["collisions"] == 1
    assert paper["steps"] == 12  # the paper's rules: contacts are counted, the run goes on
    onset = next(e["step"] for e in barn["contacts"])
    assert barn["steps"] == onset < 12  # BARN's: it ends at the contact onset
    assert paper["trajectory"][: onset + 1] == barn["trajectory"]  # the same run up to there
    assert "barn_score" not in barn  # not a BARN course: no score


def test_tables_show_the_score_where_records_carry_it():
    from odg.analysis.results import records_to_frame
    from odg.analysis.tables import table_markdown
    from odg.analysis.tables_ci import ci_markdown

    def rec(method, world, score, **kw):
        return {"method": method, "env": f"barn_{world}", "path": 1, "seed": 0, "success": score > 0,
                "closeness_m": 0.9, "collided": False, "collisions": 0, "spl": 0.9, "path_length_m": 10.0,
                "shortest_path_m": 9.0, "steps": 100, "sim_time_s": 25.0, "wall_time_s": 1.0, "barn_score": score, **kw}

    old = [{k: v for k, v in rec(m, w, 0.5).items() if k != "barn_score"} for m in ("odg_full", "mppi") for w in (0, 5)]
    df_old = records_to_frame(old)
    assert "barn_score" not in df_old.columns and "Score" not in table_markdown(df_old, "barn_0")
    new = [rec("odg_full", 0, 0.5), rec("odg_full", 5, 0.25), rec("mppi", 0, 0.0), rec("mppi", 5, 0.125)]
    df = records_to_frame(new + [dict(rec("mppi", 10, 0.0), barn_score=None)])
    assert df["barn_score"].isna().sum() == 1
    md = table_markdown(df, "barn_5")
    assert "P1 Score" in md and "| 0.250 |" in md.replace("**", "")
    ci = ci_markdown(records_to_frame(new))
    assert "Score ↑" in ci and "0.375" in ci  # odg_full's mean over its two worlds


def test_sweeps_report_and_choose_on_disjoint_worlds():
    def params(name):
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            cfg = compose("config", overrides=[f"+sweep={name}"], return_hydra_config=True)
        return cfg.hydra.sweeper.params

    rep, val = params("barn"), params("barn_val")
    worlds = {k: set(eval(str(p["env.world"]), {"range": range})) for k, p in (("rep", rep), ("val", val))}
    assert worlds["rep"] == set(range(0, 250, 5)) and len(worlds["val"]) == 25 and not worlds["rep"] & worlds["val"]
    assert str(rep.episode) == "barn" and set(str(rep.robot).split(",")) == {"turtlebot4", "jackal"}
    assert set(str(rep.method).split(",")) == {"nomad", "navidiffusor", "odg_noca", "odg_full", "odg_plus_geo", "mppi"}
