"""odg/analysis/variant_table.py: one method under config variants, per env family and sensor setting."""

from __future__ import annotations

import pytest
from conftest import load_runner

from odg.analysis.archive import write_archive
from odg.analysis.variant_table import config_value, sensors_setting, variant_markdown, variant_rows


def _rec(env, path, seed, success, loc=None, levels=None, scale=1.0, err=0.0):
    """A record as run.py writes one: the erring factors in the config's sensors group and the
    record's ``sensors`` block (absent with ideal sensors)."""
    cfg = {"localizer": loc or None, "sensors": {"_target_": "odg.sensors.Sensors", "scale": scale, **(levels or {})}}
    rec = {"method": "m", "env": env, "path": path, "seed": seed, "success": success, "collided": False, "spl": 1.0 * success,
           "config": cfg,
           "trajectory": [[0, 0, 0], [1, 0, 0]], "odometry": [[0, 0, 0], [1 + err, 0, 0]]}
    if levels:
        rec["sensors"] = {"levels": levels}
    return rec


def test_rows_pair_each_variant_with_the_reference_over_the_same_episodes():
    loc = {"_target_": "odg.mapping.map_localization.MapLocalizer", "max_dist_m": 0.3}
    drive = {"actuation": {"latency_periods": 0.5, "speed_error_std": 0.1, "turn_error_std": 0.1}, "onboard": None}
    recs = [_rec(f"office_{i}", 1, 0, i < 5, levels=drive, scale=2) for i in range(8)]
    recs += [_rec(f"office_{i}", 1, 0, i < 7, loc=loc, levels=drive, scale=2, err=0.1 * i) for i in range(8)]
    recs += [_rec("office_0", 1, 0, True)]  # ideal sensors: a row of its own, no reference there
    rows = variant_rows(recs, ["localizer._target_", "localizer.max_dist_m"])
    assert [(r["env"], r["sensors"], tuple(r["variant"].values())) for r in rows] == [
        ("office", "actuation x2", ("none", "none")),
        ("office", "actuation x2", ("odg.mapping.map_localization.MapLocalizer", "0.3")), ("office", "ideal", ("none", "none"))]
    base, fixed = rows[0], rows[1]
    assert fixed["sr"].mean == pytest.approx(7 / 8) and base["sr"].mean == pytest.approx(5 / 8)
    assert (fixed["lost"], fixed["gained"], fixed["pairs"]) == (0, 2, 8) and fixed["p"] == pytest.approx(0.5)
    assert base["p"] is None and fixed["err_max"] == pytest.approx(0.7) and fixed["err_median"] == pytest.approx(0.35)
    md = variant_markdown(rows)
    assert "| m | office | actuation x2 | MapLocalizer | 0.3 | 8 | 0.88" in md and "| reference |" in md


def test_unset_groups_and_ideal_sensors_read_as_such():
    r = _rec("randobs", 1, 0, True)
    assert config_value(r, "localizer._target_") == "none" and config_value(r, "sensors.scale") == 1.0
    assert sensors_setting(r) == "ideal"
    every = {k: {"x": 1} for k in ("onboard", "overhead", "calibration", "actuation")}
    assert sensors_setting(_rec("randobs", 1, 0, True, levels=every)) == "realistic"


def test_runner_tests_against_a_named_reference_value(tmp_path):
    """``--reference``: a method's own setting (here 1.0) is the row the others are paired with;
    a count of values that does not match the keys is a one-line error."""
    runner = load_runner("variant_table")

    recs = []
    for age, wins in ((1.0, 3), (3.0, 4)):
        for i in range(4):
            r = _rec(f"office_{i}", 1, 0, i < wins)
            r["config"]["memory"] = {"movers": {"max_age_s": age}}
            recs.append(r)
    path = write_archive(recs, tmp_path / "records.jsonl.gz")
    assert runner.main([str(path), "--key", "memory.movers.max_age_s", "--reference", "1.0", "--out", str(tmp_path)]) == 0
    md = (tmp_path / "variant_table.md").read_text()
    assert "| m | office | ideal | 1.0 | 4 |" in md and "| reference |" in md and "| 0 / 1 (4) | 1.000 |" in md
    with pytest.raises(SystemExit) as bad:
        runner.main([str(path), "--key", "memory.movers.max_age_s", "--reference", "1.0,2", "--out", str(tmp_path)])
    assert bad.value.code == 2


def test_runs_touching_a_person_show_where_a_group_had_one():
    """The column appears when some group's routes had a person crossing; a group without one reads '–'."""
    recs = []
    for i in range(4):
        r = _rec(f"office_{i}", 1, 0, True)
        r["moving_obstacles"], r["moving_collisions"] = [{"name": "moving_0:person"}], int(i < 3)
        recs.append(r)
    recs.append(_rec("randobs", 1, 0, True))
    rows = variant_rows(recs, ["localizer._target_"])
    assert [(r["env"], r["people"], r["touching"]) for r in rows] == [("office", True, 3), ("randobs", False, 0)]
    md = variant_markdown(rows)
    assert "runs touching a person" in md and "0.00] | 3 | 1.000 |" in md and "0.00] | – | 1.000 |" in md
    assert "runs touching a person" not in variant_markdown(variant_rows(recs[-1:], ["localizer._target_"]))
