"""Contact records: a scripted drive that touches a known body records that body, its kind,
the push and the closest approach; a scripted episode has known success / collision / SPL."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from odg.eval.contacts import ContactLog, summarise
from odg.eval.episode import EpisodeSettings, prepare_scene, run_episode
from odg.eval.method import compose_method
from odg.guidance.base import CostGuidance
from odg.selection.passthrough import PassThroughSelector
from odg.sim.layout import parse_layout
from odg.sim.world import World

ROOM = {"name": "contact_room", "room": {"size": [4.0, 2.0], "wall_height": 1.0},
        "furniture": [{"kind": "box", "center": [2.0, 1.75], "size": [0.4, 0.3], "height": 0.5}],
        "paths": [{"start": [0.5, 1.0, 0], "goal": [3.5, 1.0]}]}


def _layout(post=(), mass=1.5):
    node = dict(ROOM, post_map_obstacles={"fixed": list(post), "mass": mass})
    return parse_layout(node, "test")


def _drive(world, v, w, seconds, log=None):
    for k in range(int(round(seconds / 0.25))):
        res = world.step(v, w, 0.25)
        if log is not None:
            log.update(k + 1, k * 0.25, res.contacts, res.contact_time_s, world.post_map_positions())
    return res


def test_pushing_a_post_map_box_is_an_impact_with_its_name_kind_push_and_clearance():
    box = {"kind": "box", "center": [1.6, 1.0], "size": [0.3, 0.3], "height": 0.4}
    with World(_layout([box])) as world:
        world.spawn_robot(0.5, 1.0, 0.0)
        world.add_post_map_obstacles(list(_layout([box]).post_map_obstacles.fixed))
        start = world.post_map_positions()
        log = ContactLog(world.bodies, world.physics_dt, start)
        before = world.post_map_clearance()
        # robot front at 0.67, box face at 1.45: 0.78 m apart
        assert before[0] == pytest.approx(0.78, abs=0.01)
        _drive(world, 0.3, 0.0, 5.0, log)
        events = log.finish()
    assert [e.body for e in events] == ["post_map_0:box"]
    e = events[0]
    assert e.kind == "post_map_obstacle" and e.index == 0 and e.impact
    assert e.t_s == pytest.approx(0.78 / 0.3, abs=0.15)  # onset when the gap closes at 0.3 m/s
    assert e.pushed_m > 0.5  # pushed along for the rest of the drive
    assert log.contact_time_s == pytest.approx(e.duration_s) and e.duration_s > 1.5
    s = summarise(events)
    assert s["collisions_by_kind"] == {"wall": 0, "furniture": 0, "post_map_obstacle": 1}
    assert s["impacts"] == 1 and s["grazes"] == 0


def test_a_wall_contact_names_the_wall_and_nothing_moves():
    with World(_layout()) as world:
        world.spawn_robot(0.5, 1.0, math.pi / 2)  # facing +y: the wall at y = 2.0
        log = ContactLog(world.bodies, world.physics_dt, world.post_map_positions())
        res = _drive(world, 0.3, 0.0, 4.0, log)
        events = log.finish()
        y = world.true_pose()[1]
    assert len(events) == 1 and events[0].kind == "wall" and events[0].body.startswith("wall_")
    assert events[0].pushed_m == 0.0
    assert y == pytest.approx(2.0 - 0.17, abs=0.04)  # stopped by the wall (the solver lets it sink in ~2.5 cm)
    assert res.contacts  # still in contact at the end


def test_a_brush_past_is_a_graze_not_an_impact():
    """Driving parallel to a fixed box face 1 mm inside the robot's radius: contact, but no
    penetration depth or force worth the name and nothing pushed."""
    box = {"kind": "box", "center": [2.0, 1.0 + 0.17 + 0.15 - 0.001], "size": [1.0, 0.3], "height": 0.4}
    with World(_layout([box], mass=0.0)) as world:
        world.spawn_robot(1.0, 1.0, 0.0)
        world.add_post_map_obstacles(list(_layout([box]).post_map_obstacles.fixed), mass=0.0)
        log = ContactLog(world.bodies, world.physics_dt, world.post_map_positions())
        _drive(world, 0.3, 0.0, 2.0, log)
        events = log.finish()
    assert events and all(e.kind == "post_map_obstacle" for e in events)
    assert not any(e.impact for e in events), [(e.max_penetration_m, e.max_normal_force_n) for e in events]


class StraightPolicy:
    """A scripted stand-in for the diffusion policy: every sample goes straight ahead at full
    speed, so the loop's semantics (stop rule, metrics, contacts) are checked on a known path."""

    metres_per_unit = 0.31 / 4.0

    def reset(self):
        pass

    def observe(self, rgb):
        pass

    def act(self, gen, guide, steps):
        pos = np.zeros((8, 8, 2))
        pos[:, :, 0] = np.arange(1, 9) * self.metres_per_unit
        return SimpleNamespace(positions_m=pos)


class NoGuidance(CostGuidance):
    active = False
    guide_steps = 0

    def cost(self, *a, **k):  # pragma: no cover - never called
        raise AssertionError


def scripted(policy, selector=None, **parts):
    """A method driven by a scripted ``policy`` without guidance (a pass-through selector unless
    one is given): the test double implements the controller's policy interface."""
    return compose_method(selector or PassThroughSelector(), policy=policy, guidance=NoGuidance(), **parts)


def _episode(post=()):
    scene = prepare_scene(_layout(post), 1)
    try:
        return scene, run_episode(scene, scripted(StraightPolicy()), EpisodeSettings(), seed=0)
    finally:
        scene.world.close()


def test_a_scripted_clear_run_succeeds_without_contact_and_its_spl_is_l_over_p():
    from odg.eval.report import contact_fields

    scene, res = _episode()
    m = res.metrics
    assert res.stopped and m.success and not m.collided and m.collisions == 0
    assert m.closeness_m <= 0.2 + 1e-9  # stopped by the stop radius on odometry (noise-free here)
    p = float(np.hypot(*np.diff(res.trajectory[:, :2], axis=0).T).sum())
    assert m.path_length_m == pytest.approx(p)
    assert m.shortest_path_m == pytest.approx(3.0, abs=0.05)
    assert m.spl == pytest.approx(m.shortest_path_m / max(p, m.shortest_path_m))
    assert m.spl_collision_free == m.spl
    f = contact_fields(res)
    assert f["contacts"] == [] and f["contact_time_s"] == 0.0 and f["min_clearance_m"] is None


def test_a_scripted_run_through_a_post_map_box_collides_and_scores_no_collision_free_spl():
    from odg.eval.report import contact_fields

    box = {"kind": "box", "center": [2.0, 1.0], "size": [0.3, 0.3], "height": 0.4}
    scene, res = _episode([box])
    m = res.metrics
    assert m.collided and m.collisions >= 1
    f = contact_fields(res)
    assert f["collisions_by_kind"]["post_map_obstacle"] >= 1 and f["collisions_by_kind"]["wall"] == 0
    assert f["contacts"][0]["body"] == "post_map_0:box" and f["contacts"][0]["impact"]
    assert f["min_clearance_m"] <= 0.0 and f["obstacle_displacement_m"] > 0.1 and f["contact_time_s"] > 0.5
    assert m.spl_collision_free == 0.0
    assert m.spl == 0.0 or m.success  # SPL counts success only; it ignores the push (reported beside it)
