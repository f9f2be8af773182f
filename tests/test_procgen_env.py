"""Procedural benchmark env (env=procgen): deterministic, three path kinds, reachable, held out."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from hydra import compose, initialize_config_dir

import odg.config  # noqa: F401  (resolvers)
import odg.factory
from odg.errors import LayoutError
from odg.planning.global_planner import inflated_costmap, plan_path, shortest_path_length
from odg.planning.segment import segment_path
from odg.sim.groundtruth import scene_grid
from odg.sim.layout import ROBOT_RADIUS, layout_from_cfg, point_obstacle_distance
from odg.sim.procgen import SEED_OFFSETS, generate_office
from odg.sim.procgen_paths import MAX_SEED, PathRules, build_procgen, overhead_map, path_kind, procgen_layout

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
SEEDS = (0, 1, 2, 3)
TRAIN_ROOMS = range(64)  # the shipped checkpoint's data_room_seeds [0, 63]


def _compose(*overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=list(overrides))


@pytest.fixture(scope="module")
def envs():
    return {s: build_procgen(s) for s in SEEDS}


def test_deterministic_and_fast():
    t = time.perf_counter()
    a = build_procgen.__wrapped__(7)  # uncached
    dt = time.perf_counter() - t
    b = build_procgen.__wrapped__(7)
    assert a.layout == b.layout and a.post_map == b.post_map and a.paths == b.paths
    assert dt < 2.0, f"generation took {dt:.2f} s"
    assert procgen_layout(7) == a.layout
    assert build_procgen(8).layout != a.layout


def test_classifier_matches_pipeline_defaults():
    rdp = yaml.safe_load((CONF / "segmenter" / "rdp.yaml").read_text())
    grid = yaml.safe_load((CONF / "planner" / "grid.yaml").read_text())
    assert PathRules().epsilon == rdp["epsilon"]
    import inspect

    defaults = {k: v.default for k, v in inspect.signature(plan_path).parameters.items()}
    for k in ("inflation_radius", "cost_scaling", "inflation_weight", "unknown_is_lethal"):
        assert defaults[k] == grid[k], k
    assert [path_kind(n) for n in (1, 2, 3, 7)] == [1, 2, 3, 3]


def test_three_path_kinds_on_the_episode_map(envs):
    eps = PathRules().epsilon
    for seed, env in envs.items():
        grid = overhead_map(env.layout)  # what an episode plans on
        counts = [segment_path(plan_path(grid, p.start[:2], p.goal, robot_radius=ROBOT_RADIUS).points, eps).num_segments
                  for p in env.layout.paths]
        assert counts[0] == 1 and counts[1] == 2 and counts[2] >= 3, (seed, counts)
        assert counts == [p.num_segments for p in env.paths]
        assert [p.kind for p in env.paths] == [1, 2, 3]
        lengths = [p.planned_length_m for p in env.paths]
        assert lengths[2] == max(lengths), (seed, lengths)


def test_reachable_with_post_map_obstacles_and_clear_endpoints(envs):
    rules = PathRules()
    for seed, env in envs.items():
        L = env.layout
        spec = L.post_map_obstacles.random
        assert 1 <= spec.count <= 3 and len(env.post_map) == spec.count, seed
        tg = scene_grid(L, env.post_map)
        free = inflated_costmap(tg, robot_radius=ROBOT_RADIUS).clearance_m >= ROBOT_RADIUS
        for k, p in enumerate(L.paths, start=1):
            ell = shortest_path_length(free, tg.resolution, tg.origin_xy, p.start[:2], p.goal)
            assert np.isfinite(ell) and ell > 0, (seed, k)
            for xy in (p.start[:2], p.goal):
                d = min(point_obstacle_distance(xy, f) for f in L.furniture)
                wall = min(xy[0], xy[1], L.room.size[0] - xy[0], L.room.size[1] - xy[1])
                assert min(d, wall) >= rules.endpoint_clearance - 0.05, (seed, k, xy)


def test_episode_places_the_same_post_map_obstacles(envs):
    from odg.eval.episode import prepare_scene

    env = envs[0]
    scene = prepare_scene(env.layout, 3)
    try:
        assert [o.center for o in scene.post_map] == [o.center for o in env.post_map]
        assert [segment_path(p).num_segments for p in scene.planned] == [p.num_segments for p in env.paths]
        assert scene.shortest_path_m > 0
    finally:
        scene.world.close()


def test_disjoint_from_training_rooms(envs):
    assert SEED_OFFSETS["eval"] >= SEED_OFFSETS["train"] + MAX_SEED
    assert SEED_OFFSETS["eval"] >= SEED_OFFSETS["val"] + MAX_SEED
    train = [generate_office(s, split="train") for s in TRAIN_ROOMS]
    for env in envs.values():
        assert 0 <= env.office_seed < MAX_SEED
        for t in train:
            assert (env.layout.room, env.layout.furniture) != (t.room, t.furniture)


def test_hydra_compose_env_seed():
    cfg = _compose("env=procgen", "env.seed=5", "method=odg_full")
    assert cfg.env.name == "procgen_5"
    parts = odg.factory.build_parts(cfg)
    assert parts.layout.name == "procgen_5" and len(parts.layout.paths) == 3
    assert parts.layout.paths == build_procgen(5).layout.paths
    assert "procgen.yaml" in parts.layout.source or "env=procgen" in parts.layout.source


@pytest.mark.parametrize("bad", ["abc", "-1", "1.5", str(MAX_SEED), "true"])
def test_bad_seed_one_line(bad):
    cfg = _compose("env=procgen", f"env.seed={bad}")
    with pytest.raises(LayoutError) as e:
        layout_from_cfg(cfg.env)
    msg = str(e.value)
    assert "\n" not in msg and "env.seed must be an integer" in msg


def test_generator_entry_errors():
    with pytest.raises(LayoutError, match="cannot import"):
        layout_from_cfg({"name": "x", "generator": {"_target_": "odg.sim.nope.f"}, "_source": "t"})
    with pytest.raises(LayoutError, match="not allowed beside generator"):
        layout_from_cfg({"name": "x", "paths": [], "_source": "t",
                         "generator": {"_target_": "odg.sim.procgen_paths.procgen_layout", "seed": 0}})
    with pytest.raises(LayoutError, match="unexpected keyword"):
        layout_from_cfg({"name": "x", "_source": "t",
                         "generator": {"_target_": "odg.sim.procgen_paths.procgen_layout", "sed": 0}})


def test_cli_bad_seed_exits_with_one_line():
    from conftest import run_main

    r = run_main(["run.py", "env=procgen", "env.seed=abc", "hydra.run.dir=/tmp/odg_test_badseed"])
    assert r.returncode == 2
    err = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and err[0].startswith("error: ") and "env.seed" in err[0], r.stderr


def test_sweep_configs():
    p = yaml.safe_load((CONF / "sweep" / "procgen.yaml").read_text())["hydra"]["sweeper"]["params"]
    assert p["env"] == "procgen" and p["env.seed"] == "range(0,30)" and p["path"] == "1,2,3"
    assert p["method"] == "nomad,navidiffusor,odg_noca,odg_full,odg_plus,odg_plus_geo"  # docs/results/procgen
    q = yaml.safe_load((CONF / "sweep" / "paper_n10.yaml").read_text())["hydra"]["sweeper"]["params"]
    assert q["seed"] == "range(0,10)" and q["env"] == "noobs,randobs"
    # sweep job dirs stay distinct per layout: env.seed is part of override_dirname
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        dirs = {compose("config", overrides=["env=procgen", f"env.seed={s}", "path=1"],
                        return_hydra_config=True).hydra.job.override_dirname for s in (1, 2, 11)}
    assert len(dirs) == 3
