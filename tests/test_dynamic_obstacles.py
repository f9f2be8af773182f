"""Moving obstacles (odg/sim/movers.py): the seeded schedule, a mover that does not yield, a
scripted episode that records the contact and the closest approach, determinism, and the
paper's envs untouched."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from odg.errors import LayoutError
from odg.eval.contacts import KINDS, ContactLog
from odg.eval.episode import EpisodeSettings, prepare_scene, run_episode
from odg.eval.report import contact_fields
from tests.test_contacts import StraightPolicy, scripted
from odg.sim import movers as M
from odg.sim.layout import DynamicObstacles, layout_from_cfg, parse_layout
from odg.sim.world import World

CONF = Path(__file__).resolve().parents[1] / "conf"
# a 6 x 5 m empty room with one straight route along y = 2: every crossing has its full 1.5 m,
# and a robot shoved along by a person does not reach a wall
HALL = {"name": "hall", "room": {"size": [6.0, 5.0], "wall_height": 1.0}, "furniture": [],
        "paths": [{"start": [0.5, 2.0, 0], "goal": [5.5, 2.0]}]}
PERSON = {"count": 1, "seed": 3, "reseed_per_episode": True}


def _compose_env(env, *overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return layout_from_cfg(compose("config", overrides=[f"env={env}", *overrides]).env)


def _crossing(**kw):
    c = dict(index=0, crossing_xy=(3.0, 2.0), start_xy=(3.0, 0.5), end_xy=(3.0, 3.5), speed=0.5,
             trigger_distance=2.0, route_fraction=0.5, angle_deg=0.0)
    return M.Crossing(**{**c, **kw})


# ------------------------------------------------------------------------------ the schedule


def test_the_mover_waits_for_the_trigger_then_walks_at_its_speed_timed_to_meet_the_robot_and_stops():
    m = M.Mover(_crossing(), robot_max_v=0.31)
    t = 0.0
    for k in range(60):  # robot approaching at 0.3 m/s from 4 m away: outside the trigger
        t = (k + 1) / 60
        assert np.array_equal(m.update(t, (3.0 - 4.0 + 0.3 * t, 2.0)), [3.0, 0.5])
    assert m.triggered_t_s is None
    while m.triggered_t_s is None:  # ... until it is within 2 m of the crossing point
        t += 1 / 60
        m.update(t, (3.0 - 4.0 + 0.3 * t, 2.0))
    d = 4.0 - 0.3 * t
    assert d <= 2.0 and d > 2.0 - 0.3 / 60 - 1e-9
    assert m.robot_speed() == pytest.approx(0.3, rel=1e-6)
    # walk start: the robot at its speed reaches the crossing when the mover does (1.5 m at 0.5 m/s)
    assert m.start_t_s == pytest.approx(m.triggered_t_s + d / 0.3 - 1.5 / 0.5, abs=1e-9)
    assert np.allclose(m.position(m.start_t_s), [3.0, 0.5])
    arrive = m.start_t_s + 1.5 / 0.5
    assert np.allclose(m.position(arrive), [3.0, 2.0])  # on the route when the robot would be
    assert np.allclose(m.position(m.start_t_s + 1.0) - m.position(m.start_t_s), [0.0, 0.5])  # 0.5 m/s
    assert np.allclose(m.position(arrive + 100.0), [3.0, 3.5])  # crossed, then stands at its end
    # a robot that stands still inside the trigger is timed at its max_v
    s = M.Mover(_crossing(), robot_max_v=0.31)
    s.update(0.0, (3.0, 1.0))
    s.update(1 / 60, (3.0, 1.0))
    assert s.start_t_s == pytest.approx(0.0 + max(0.0, 1.0 / 0.31 - 1.5 / 0.5))


def test_seeded_crossings_cross_the_route_at_speeds_in_range_and_are_deterministic():
    layout = _compose_env("randobs_dynamic")
    assert layout.dynamic_obstacles.count == 1 and layout.dynamic_obstacles.speed_range == (0.3, 0.6)
    for path in (1, 2, 3):
        scene = prepare_scene(layout, path)
        scene.world.close()
        route = scene.planned[path - 1]
        for seed in (0, 1, 2, 3):
            cs = M.episode_crossings(layout, path, route, scene.post_map, seed)
            assert cs == M.episode_crossings(layout, path, route, scene.post_map, seed)  # deterministic
            (c,) = cs
            assert 0.3 <= c.speed <= 0.6
            cp = np.asarray(c.crossing_xy)
            assert np.min(np.hypot(*(route - cp).T)) < 0.06  # the crossing point lies on the route
            # start and end on opposite sides of the route's local direction: the walk crosses it
            i = int(np.argmin(np.hypot(*(route - cp).T)))
            tan = route[min(i + 3, len(route) - 1)] - route[max(i - 3, 0)]
            side = lambda p: np.sign(np.cross(tan, np.subtract(p, cp)))  # noqa: E731
            assert side(c.start_xy) == -side(c.end_xy) != 0
            assert np.hypot(*np.subtract(c.start_xy, cp)) >= M.MIN_APPROACH_M - 1e-9
            assert np.hypot(*np.subtract(c.end_xy, cp)) >= M.exit_distance(0.25, 0.17) - 1e-9
            assert abs(c.angle_deg) <= 30.0
        draws = {M.episode_crossings(layout, path, route, scene.post_map, s)[0].speed for s in range(4)}
        assert len(draws) == 4  # re-drawn per episode seed
    fixed = replace(layout, dynamic_obstacles=replace(layout.dynamic_obstacles, reseed_per_episode=False))
    assert M.episode_crossings(fixed, 3, route, scene.post_map, 0) == M.episode_crossings(fixed, 3, route, scene.post_map, 7)


def test_the_world_moves_the_body_on_its_schedule():
    with World(parse_layout(HALL, "test")) as world:
        world.spawn_robot(0.5, 2.0, 0.0)
        world.add_movers([_crossing()])
        (mover, body), = world.movers
        pos = lambda: np.array(world.bc.getBasePositionAndOrientation(body)[0])  # noqa: E731
        world.step(0.0, 0.0, 1.0)  # the robot 2.5 m away: no trigger, the person stands
        assert mover.triggered_t_s is None and np.allclose(pos(), [3.0, 0.5, 0.85])
        world.set_pose(2.0, 2.0, 0.0)  # now 1 m away: triggered, timed for a robot at max_v
        world.step(0.0, 0.0, 0.25)
        assert mover.triggered_t_s == pytest.approx(1.0 + 1 / 60)
        world.step(0.0, 0.0, 4.0)
        expect = mover.position(world.time_s)
        assert np.allclose(pos()[:2], expect) and 0.5 < expect[1] < 3.5  # walking, on its schedule
        assert world.time_s == pytest.approx(5.25)


# ------------------------------------------------------------------------------ it does not yield


def test_the_robot_cannot_push_a_mover_and_the_contact_is_named_and_kinded():
    standing = _crossing(start_xy=(2.0, 2.0), end_xy=(2.0, 3.5), crossing_xy=(2.0, 2.0), trigger_distance=1e-3)
    with World(parse_layout(HALL, "test")) as world:
        world.spawn_robot(0.8, 2.0, 0.0)  # 0.78 m in front of the person, driving at it
        world.add_movers([standing])
        (_, body), = world.movers
        before = world.bc.getBasePositionAndOrientation(body)
        log = ContactLog(world.bodies, world.physics_dt, world.post_map_positions())
        for k in range(16):  # 4 s at 0.3 m/s: 1.2 m of commanded travel into it
            res = world.step(0.3, 0.0, 0.25)
            log.update(k + 1, k * 0.25, res.contacts, res.contact_time_s, world.post_map_positions())
            assert world.bc.getBasePositionAndOrientation(body) == before  # not moved a bit
        events = log.finish()
        x = world.true_pose()[0]
    assert x < 2.0 - 0.25 - 0.17 + 0.05  # the robot was stopped, the person was not pushed
    assert [e.body for e in events] == ["moving_0:person"]
    assert events[0].kind == "moving_obstacle" and events[0].pushed_m == 0.0
    assert world.movers[0][0].min_clearance_m <= 0.01


# ------------------------------------------------------------------------------ a scripted episode


class _StopAt(StraightPolicy):
    """Scripted policy: straight ahead at full speed until the robot's true x reaches ``x``, then
    every sample is zero (the PD law commands v = w = 0): the robot stands on the crossing line."""

    def __init__(self, world, x):
        self.world, self.x = world, x

    def act(self, gen, guide, steps):
        out = super().act(gen, guide, steps)
        if self.world.true_pose()[0] >= self.x - 0.04:
            out.positions_m[:] = 0.0
        return out



def _stand_on_crossing(seed=0):
    layout = parse_layout(dict(HALL, dynamic_obstacles=PERSON), "test")
    scene = prepare_scene(layout, 1, episode_seed=seed)
    try:
        (mover, _), = scene.world.movers
        res = run_episode(scene, scripted(_StopAt(scene.world, mover.crossing.crossing_xy[0])),
                          EpisodeSettings(time_budget_s=16.0), seed=seed)
    finally:
        scene.world.close()
    return res


def test_a_robot_standing_on_the_crossing_line_is_hit_and_the_record_says_so():
    res = _stand_on_crossing()
    f = contact_fields(res)
    (m,) = res.moving
    assert m["triggered_t_s"] is not None and m["start_t_s"] >= m["triggered_t_s"]
    assert f["collisions_by_kind"] == {"wall": 0, "furniture": 0, "post_map_obstacle": 0, "moving_obstacle": 1}
    ev = [c for c in f["contacts"] if c["kind"] == "moving_obstacle"]
    assert [c["body"] for c in ev] == ["moving_0:person"] and ev[0]["t_s"] >= m["start_t_s"]
    assert f["moving_collisions"] == 1 and res.metrics.collided  # CR counts it
    assert f["min_moving_clearance_m"] <= 0.01 and f["min_moving_clearance_m"] == m["min_clearance_m"]
    assert f["moving_obstacles"][0]["name"] == "moving_0:person"
    again = _stand_on_crossing()  # deterministic per seed
    assert np.array_equal(again.trajectory, res.trajectory) and again.moving == res.moving


# ------------------------------------------------------------------------------ paper envs unchanged


def test_paper_envs_have_no_movers_no_extra_bodies_and_no_new_record_fields(monkeypatch):
    for env in ("noobs", "randobs", "randobs_fixed"):
        assert _compose_env(env).dynamic_obstacles == DynamicObstacles()
    layout = _compose_env("randobs")
    monkeypatch.setattr(World, "_move_movers", lambda *a: (_ for _ in ()).throw(AssertionError("mover code ran")))
    scene = prepare_scene(layout, 1)
    try:
        w = scene.world
        assert w.movers == [] and w.bc.getNumBodies() == 1 + len(w.bodies)  # floor + walls, furniture, post-map
        assert {b.kind for b in w.bodies.values()} <= set(KINDS)
        res = run_episode(scene, scripted(_StopAt(w, 99.0)), EpisodeSettings(time_budget_s=6.0), seed=0)
    finally:
        scene.world.close()
    f = contact_fields(res)
    assert res.moving == [] and set(f["collisions_by_kind"]) == set(KINDS)
    assert not {"min_moving_clearance_m", "moving_collisions", "moving_obstacles"} & set(f)


def test_a_bad_dynamic_block_is_one_line_naming_the_field():
    for bad, field in (({"shape": "robot"}, "shape"), ({"speed_range": [0.6, 0.3]}, "speed_range"),
                       ({"angle_jitter_deg": 95}, "angle_jitter_deg"), ({"colour": 1}, "colour")):
        with pytest.raises(LayoutError, match=rf"dynamic_obstacles\.{field}") as e:
            parse_layout(dict(HALL, dynamic_obstacles={"count": 1, **bad}), "x.yaml")
        assert "\n" not in str(e.value)
    tight = dict(HALL, room={"size": [6.0, 0.9]}, paths=[{"start": [0.5, 0.45, 0], "goal": [5.5, 0.45]}])
    with pytest.raises(LayoutError, match="could not place mover 1 of 1"):
        M.episode_crossings(parse_layout(dict(tight, dynamic_obstacles=PERSON), "t"), 1,
                            np.array([[0.5, 0.45], [5.5, 0.45]]), [])


def test_procgen_takes_a_dynamic_block():
    layout = _compose_env("procgen_dynamic", "env.seed=4")
    assert layout.name == "procgen_dynamic_4" and layout.dynamic_obstacles.count == 1
    assert _compose_env("procgen", "env.seed=4").dynamic_obstacles.count == 0


def test_tables_show_the_moving_columns_beside_cr_only_where_there_are_movers():
    from odg.analysis.results import records_to_frame
    from odg.analysis.tables import table_markdown

    base = dict(method="odg_full", path=1, success=True, closeness_m=0.1, collided=True, spl=0.9)
    recs = [dict(base, env="randobs", seed=0),
            dict(base, env="randobs_dynamic", seed=0, moving_collisions=1, min_moving_clearance_m=-0.1),
            dict(base, env="randobs_dynamic", seed=1, moving_collisions=0, min_moving_clearance_m=0.5)]
    df = records_to_frame(recs)
    assert df.loc[df.env == "randobs", ["moving_collided", "min_moving_clearance_m"]].isna().all().all()
    head = [ln for ln in table_markdown(df, "randobs_dynamic").splitlines() if ln.startswith("| Method")][0]
    assert head.split(" | ")[3:6] == ["P1 CR", "P1 MCR", "P1 MClr."]
    row = [ln for ln in table_markdown(df, "randobs_dynamic").splitlines() if ln.startswith("| ODG")][0]
    assert row.split(" | ")[4:6] == ["**0.50**", "**0.20**"]  # half the runs touched it; mean clearance
    assert "MCR" not in table_markdown(df, "randobs")
    assert "MCR" not in table_markdown(records_to_frame(recs[:1]), "randobs")
