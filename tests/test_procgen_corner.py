"""Post-map obstacles at a corner of the route (``env=procgen_val_corner``): the val offices on
which a detour's side is chosen (docs/safety.md). The benchmark's own placement is untouched."""

from __future__ import annotations

import numpy as np
import pytest

from odg.errors import LayoutError
from odg.sim.layout import parse_layout
from odg.sim.obstacles import route_corners
from odg.sim.procgen_paths import PathRules, _Scene, build_procgen


def _distances_to_corners(env):
    scene = _Scene(env.layout, PathRules())
    corners = [route_corners(scene.plan(np.asarray(p.start[:2]), np.asarray(p.goal))[0].points)
               for p in env.layout.paths]
    out = []
    for k, o in enumerate(env.post_map):
        c = corners[k % len(corners)]
        out.append(float(np.min(np.hypot(*(c - np.asarray(o.center)).T))) if len(c) else None)
    return out


@pytest.mark.parametrize("seed", [0, 3])
def test_corner_obstacles_sit_on_a_corner_of_their_route(seed):
    env = build_procgen(seed, (3, 3), split="val", post_map_placement="corner")
    assert env.layout.post_map_obstacles.random.placement == "corner"
    d = _distances_to_corners(env)
    assert [p.kind for p in env.paths] == [1, 2, 3]
    assert d[0] is None  # the straight path has no corner: its obstacle lies along the route
    assert all(v is not None and v <= 0.3 for v in d[1:]), d  # within 4 sigma of the 0.08 m jitter


def test_the_benchmark_placement_is_along_the_route_and_unchanged_by_the_option():
    a = build_procgen(0, (3, 3), split="val")
    b = build_procgen(0, (3, 3), split="val", post_map_placement="route")
    assert a.layout.post_map_obstacles.random.placement == "route"
    assert [o.center for o in a.post_map] == [o.center for o in b.post_map]
    assert max(v for v in _distances_to_corners(a) if v is not None) > 0.3


def test_unknown_placement_is_one_line():
    with pytest.raises(LayoutError, match="post_map_placement must be one of route, corner, got 'edge'"):
        build_procgen(0, (1, 1), split="val", post_map_placement="edge")
    node = {"name": "t", "room": {"size": [4.0, 3.0]}, "paths": [{"start": [0.5, 0.5, 0.0], "goal": [3.5, 2.5]}],
            "post_map_obstacles": {"random": {"count": 1, "placement": "edge"}}}
    with pytest.raises(LayoutError, match=r"post_map_obstacles\.random\.placement.*expected one of route, corner"):
        parse_layout(node, "test.yaml")
