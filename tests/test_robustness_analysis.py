"""SR and CR against sensor-error levels (odg/analysis/robustness_sweep.py) on hand-made records."""

from __future__ import annotations

import pytest

from odg.analysis.robustness_sweep import aggregate, cause_table, factor_and_level, failure_cause, figure, path_table
from odg.errors import OdgError


def _rec(method, path, success, collided=False, sensors=None, scale=1.0, **extra):
    cfg = {"env": {"name": "randobs"}, "path": path, "seed": 0}
    if sensors:
        cfg["sensors"] = {"_target_": "odg.sensors.Sensors", "scale": scale, **{k: {"x": 1} for k in sensors}}
    r = {"method": method, "env": "randobs", "path": path, "seed": 0, "success": success, "collided": collided,
         "closeness_m": 0.2, "spl": 1.0 if success else 0.0, "config": cfg, "stopped": False}
    if sensors:
        r["sensors"] = {"levels": {}}
    return {**r, **extra}


def test_factor_level_and_cause_of_a_record():
    assert factor_and_level(_rec("mppi", 1, True)) == ("ideal", 0.0)
    assert factor_and_level(_rec("mppi", 1, True, sensors=["onboard"], scale=2.0)) == ("onboard", 2.0)
    assert factor_and_level(_rec("mppi", 1, True, sensors=["onboard", "actuation"])) == ("realistic", 1.0)
    drive = _rec("mppi", 1, True, sensors=["actuation"])
    parts = {"latency_periods": 0.5, "speed_error_std": 0.05, "turn_error_std": 0.05}
    for zero, name in (((), "actuation"), (("latency_periods",), "actuation: slip"),
                       (("speed_error_std", "turn_error_std"), "actuation: latency")):
        drive["config"]["sensors"]["actuation"] = {**parts, **{k: 0.0 for k in zero}}
        assert factor_and_level(drive) == (name, 1.0)
    assert failure_cause(_rec("mppi", 1, True)) == "success"
    assert failure_cause(_rec("mppi", 1, False, failure={"stage": "map"})) == "no path on the sensed map"
    assert failure_cause(_rec("mppi", 1, False, stopped=True)) == "stopped short of the goal"
    assert failure_cause(_rec("mppi", 1, False)) == "time-out"


def test_aggregate_puts_the_ideal_run_at_level_zero_of_every_factor():
    ideal = [_rec("mppi", p, True) for p in (1, 2, 3)]
    noisy = ([_rec("mppi", p, p != 3, p == 2, ["onboard"], 1.0) for p in (1, 2, 3)]
             + [_rec("mppi", p, False, sensors=["actuation"], scale=2.0, failure={"stage": "map"}) for p in (1, 2, 3)])
    agg = aggregate(noisy, ideal)
    on = agg[(agg.factor == "onboard")].set_index("level")
    assert on.loc[0.0, "SR"] == 1.0 and on.loc[1.0, "SR"] == pytest.approx(2 / 3) and on.loc[1.0, "CR"] == pytest.approx(1 / 3)
    act = agg[agg.factor == "actuation"].set_index("level")
    assert act.loc[0.0, "n"] == 3 and act.loc[2.0, "no_path"] == 1.0 and act.loc[2.0, "clusters"] == 3
    assert figure(agg).axes and "| mppi | 6 |" in cause_table(noisy)
    with pytest.raises(OdgError, match="no record has a sensor error"):
        aggregate(ideal)


def test_level_zero_is_the_same_episodes_and_the_first_ideal_archive_wins():
    noisy = [_rec("mppi", p, True, sensors=["onboard"]) for p in (1, 2)]
    first = [_rec("mppi", p, p == 1) for p in (1, 2, 3)]  # path 3 did not run with erring sensors
    later = [_rec("mppi", p, True) for p in (1, 2)]  # the same episodes from a second archive
    zero = aggregate(noisy, first + later).set_index("level").loc[0.0]
    assert zero["n"] == 2 and zero["SR"] == 0.5


def test_causes_per_factor_and_successes_per_path():
    recs = ([_rec("odg_people", p, p == 1, sensors=["actuation"], stopped=p == 2) for p in (1, 2, 3)]
            + [_rec("odg_people", p, True, sensors=["onboard"]) for p in (1, 2)]
            + [_rec("odg_people", p, True) for p in (1, 2, 3)])
    causes = cause_table(recs, by_factor=True).splitlines()
    assert causes[0].startswith("| factor | level | method | n | success |")
    assert [c.split(" | ")[0] for c in causes[2:]] == ["| ideal", "| onboard", "| actuation"]  # FACTORS' order
    assert "| actuation | 1 | odg_people | 3 | 1 (0 touched) | 0 | 1 (0 touched) | 1 (0 touched) |" in causes
    paths = path_table(recs)
    assert "| actuation | 1 | odg_people | 1 of 1 | 0 of 1 | 0 of 1 |" in paths
    assert "| onboard | 1 | odg_people | 1 of 1 | 1 of 1 |  |" in paths  # path 3 not run
    assert cause_table(recs).splitlines()[2] == "| odg_people | 8 | 6 (0 touched) | 0 | 1 (0 touched) | 1 (0 touched) |"
