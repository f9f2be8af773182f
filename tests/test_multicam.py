"""Several overhead cameras: the corridor layout, per-camera grids and their fusion (build_map)."""

from __future__ import annotations

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from scipy.ndimage import distance_transform_edt

from conftest import ROOT
from odg.factory import instantiate_part
from odg.errors import PlanningError
from odg.eval.episode import _fuse, build_map
from odg.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from odg.sim.groundtruth import footprint_mask, scene_grid
from odg.sim.layout import layout_from_cfg
from odg.sim.world import World, layout_overhead_pose

F, O, U = FREE, OCCUPIED, UNKNOWN


def _g(rows) -> OccupancyGrid:
    return OccupancyGrid(np.array(rows, np.int8), (0.0, 0.0), 0.05)


# ------------------------------------------------------------------ _fuse on tiny grids
def test_fuse_occupied_wins_and_free_fills_unknown():
    a = _g([[F, F, F], [U, U, U], [O, O, O]])
    b = _g([[F, U, O], [F, U, O], [F, U, O]])
    want = [[F, F, O], [F, U, O], [O, O, O]]
    assert _fuse([a, b]).grid.tolist() == want
    assert _fuse([b, a]).grid.tolist() == want  # order does not matter
    assert _fuse([a]).grid.tolist() == a.grid.tolist()
    assert _fuse([a, b]).origin_xy == a.origin_xy and _fuse([a, b]).resolution == a.resolution


def test_fuse_of_three_and_input_untouched():
    a, b, c = _g([[U, U, F]]), _g([[U, F, U]]), _g([[O, U, U]])
    before = a.grid.copy()
    fused = _fuse([a, b, c])
    assert fused.grid.tolist() == [[O, F, F]] and fused.grid.dtype == np.int8
    assert (a.grid == before).all()
    # an observer that saw free cannot clear another's obstacle, whatever the order
    assert _fuse([_g([[O]]), _g([[F]]), _g([[U]])]).grid.tolist() == [[O]]
    assert _fuse([_g([[U]]), _g([[F]]), _g([[O]])]).grid.tolist() == [[O]]


# ------------------------------------------------------------------ the corridor
@pytest.fixture(scope="module")
def corridor():
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["env=corridor"])
    layout = layout_from_cfg(cfg.env)
    mapper = instantiate_part(cfg.mapper.overhead, "mapper.overhead")
    planner = instantiate_part(cfg.planner, "planner")
    t = layout.room.wall_thickness
    bounds = (-t, -t, layout.room.size[0] + t, layout.room.size[1] + t)
    with World(layout) as world:
        frames, fused = build_map(world, mapper)
    singles = [mapper(f.depth, f.intrinsics, f.calibration, bounds=bounds) for f in frames]
    truth = scene_grid(layout)
    return layout, singles, fused, truth, planner


def test_corridor_cameras_are_realistic_and_split_the_room(corridor):
    layout, singles, fused, truth, _ = corridor
    assert layout.room.size == (18.0, 5.2) and len(layout.overhead_cameras) == 3
    for i in range(3):
        pos, _ = layout_overhead_pose(layout, i)
        assert 2.5 <= pos[2] <= 3.0  # ceiling mount
    assert all(g.shape == truth.shape and g.origin_xy == truth.origin_xy for g in singles + [fused])


def _true_free(truth) -> np.ndarray:
    return truth.grid == FREE


def test_each_single_camera_leaves_much_of_the_room_unknown(corridor):
    _, singles, _, truth, _ = corridor
    free = _true_free(truth)
    fractions = [((g.grid == UNKNOWN) & free).sum() / free.sum() for g in singles]
    assert all(f > 0.30 for f in fractions), fractions
    # each camera sees its own part: their FREE cells are mostly disjoint at the far ends
    seen = [(g.grid == FREE) & free for g in singles]
    assert not (seen[0] & seen[2]).any()


def test_the_fused_grid_covers_the_room(corridor):
    layout, singles, fused, truth, _ = corridor
    free = _true_free(truth)
    unknown = (fused.grid == UNKNOWN) & free
    assert unknown.sum() / free.sum() < 0.10
    # away from furniture (its occlusion shadows and tops out of view), almost nothing is unknown
    furn = footprint_mask(layout.furniture, truth.shape, truth.origin_xy, truth.resolution)
    far = distance_transform_edt(~furn) * truth.resolution > 0.8
    assert (unknown & far).sum() / (free & far).sum() < 0.01
    # fusion never loses evidence: every cell a single camera saw is known in the fused grid
    for g in singles:
        assert ((g.grid != UNKNOWN) & (fused.grid == UNKNOWN)).sum() == 0
        assert ((g.grid == OCCUPIED) & (fused.grid != OCCUPIED)).sum() == 0
    # and it is right: almost no true free cell is mapped occupied
    assert ((fused.grid == OCCUPIED) & free).sum() / free.sum() < 0.01


def test_the_long_path_needs_all_cameras(corridor):
    layout, singles, fused, _, planner = corridor
    spec = layout.path(3)
    planned = planner(fused, spec.start[:2], spec.goal)
    assert planned.length_m > 16.0
    for g in singles:  # unknown is lethal: no single camera's grid connects the corridor's ends
        with pytest.raises(PlanningError):
            planner(g, spec.start[:2], spec.goal)
    for k in (1, 2, 3):  # every path plans on the fused grid
        planner(fused, layout.path(k).start[:2], layout.path(k).goal)
