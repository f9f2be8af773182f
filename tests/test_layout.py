"""Layout schema (odg/sim/layout.py): the shipped layouts parse; every fault is one LayoutError line
naming the file and the field."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from odg.errors import LayoutError, OdgError
from odg.sim.layout import Layout, load_layout_file, parse_layout

ROOT = Path(__file__).resolve().parents[1]
NOOBS = ROOT / "conf" / "env" / "noobs.yaml"

BASE = {
    "name": "t",
    "room": {"size": [3.0, 3.0]},
    "furniture": [{"kind": "box", "center": [1.5, 1.5], "size": [0.5, 0.5], "height": 0.5}],
    "paths": [{"start": [0.5, 0.5, 0], "goal": [2.5, 2.5]}],
}
SRC = "user/env/t.yaml"


def _with(**edits) -> dict:
    node = copy.deepcopy(BASE)
    for path, value in edits.items():
        keys = path.split("__")
        d = node
        for k in keys[:-1]:
            d = d[int(k)] if isinstance(d, list) else d[k]
        last = keys[-1]
        if value is _DELETE:
            del d[last]
        elif isinstance(d, list):
            d[int(last)] = value
        else:
            d[last] = value
    return node


_DELETE = object()


def _err(node) -> str:
    with pytest.raises(LayoutError) as ei:
        parse_layout(node, source=SRC)
    msg = str(ei.value)
    assert "\n" not in msg, msg
    assert msg.startswith(SRC + ":"), msg
    assert isinstance(ei.value, OdgError)
    return msg


def test_noobs_parses():
    lay = load_layout_file(NOOBS)
    assert isinstance(lay, Layout)
    assert lay.name == "noobs"
    assert lay.room.size == (9.2, 5.2)
    assert len(lay.paths) == 3
    assert {f.kind for f in lay.furniture} >= {"table", "chair", "bin"}
    assert lay.source == str(NOOBS)
    assert len(lay.overhead_cameras) == 1 and lay.overhead_cameras[0].height is None  # auto placement
    assert lay.path(1).start == (1.2, 3.6, 0.0)
    with pytest.raises(LayoutError, match="path=4"):
        lay.path(4)


def test_base_parses():
    lay = parse_layout(BASE, source=SRC)
    assert lay.furniture[0].footprint().shape == (4, 2)


def test_missing_room_size():
    msg = _err(_with(room__size=_DELETE))
    assert "room.size" in msg and "missing" in msg


def test_size_wrong_type():
    msg = _err(_with(room__size="big"))
    assert "room.size" in msg and "'big'" in msg


@pytest.mark.parametrize("bad", [[-3.0, 3.0], [3.0, 0.0]])
def test_size_not_positive(bad):
    msg = _err(_with(room__size=bad))
    assert "room.size[" in msg and "> 0" in msg


def test_furniture_size_not_positive():
    node = _with()
    node["furniture"][0]["size"] = [0.5, -0.1]
    msg = _err(node)
    assert "furniture[0].size[1]" in msg


def test_furniture_outside_room():
    node = _with()
    node["furniture"][0]["center"] = [2.9, 1.5]
    msg = _err(node)
    assert "furniture[0]" in msg and "outside" in msg


def test_start_overlaps_furniture():
    node = _with()
    node["paths"][0]["start"] = [1.5, 1.5, 0]
    msg = _err(node)
    assert "paths[0].start" in msg and "furniture[0]" in msg


def test_start_within_robot_radius_of_furniture():
    node = _with()
    node["paths"][0]["start"] = [1.5 - 0.25 - 0.1, 1.5, 0]  # 0.1 m from the box, robot radius 0.17
    msg = _err(node)
    assert "paths[0].start" in msg


def test_goal_outside_room():
    node = _with()
    node["paths"][0]["goal"] = [3.5, 2.5]
    msg = _err(node)
    assert "paths[0].goal" in msg and "outside" in msg


def test_goal_too_close_to_wall():
    node = _with()
    node["paths"][0]["goal"] = [2.95, 2.5]
    assert "paths[0].goal" in _err(node)


def test_unknown_furniture_kind():
    node = _with()
    node["furniture"][0]["kind"] = "sofa"
    msg = _err(node)
    assert "furniture[0].kind" in msg and "'sofa'" in msg and "table" in msg


def test_missing_paths_and_bad_path_vector():
    assert "paths" in _err(_with(paths=_DELETE))
    node = _with()
    node["paths"][0]["start"] = [0.5, 0.5]
    assert "paths[0].start" in _err(node)


def test_bad_overhead_camera():
    node = _with(overhead_camera={"tilt_deg": "steep"})
    assert "overhead_camera.tilt_deg" in _err(node)


def test_malformed_yaml_file(tmp_path):
    f = tmp_path / "broken.yaml"
    f.write_text("name: broken\nroom: {size: [3, 3]}\nfurniture:\n  - {kind: box, center: [1, 1]\npaths: []\n")
    with pytest.raises(LayoutError) as ei:
        load_layout_file(f)
    msg = str(ei.value)
    assert "\n" not in msg
    assert str(f) in msg and "line" in msg
    line = int(msg.split("line ")[1].split(":")[0].split()[0])
    assert 4 <= line <= 5, msg


def test_yaml_file_names_file_and_field(tmp_path):
    f = tmp_path / "bad_field.yaml"
    node = _with()
    node["furniture"][0]["height"] = "tall"
    f.write_text(yaml.safe_dump(node))
    with pytest.raises(LayoutError) as ei:
        load_layout_file(f)
    assert str(ei.value).startswith(f"{f}: furniture[0].height")


def test_missing_file(tmp_path):
    with pytest.raises(LayoutError, match="not found"):
        load_layout_file(tmp_path / "nope.yaml")


def test_post_map_obstacle_mass():
    """Light and pushable by default; ``mass: 0`` makes them immovable (randobs_fixed)."""
    assert parse_layout(BASE, source=SRC).post_map_obstacles.mass == 1.5
    node = copy.deepcopy(BASE)
    node.setdefault("post_map_obstacles", {})["mass"] = 0.0
    assert parse_layout(node, source=SRC).post_map_obstacles.mass == 0.0
    node["post_map_obstacles"]["mass"] = -1
    with pytest.raises(LayoutError, match="post_map_obstacles.mass"):
        parse_layout(node, source=SRC)
