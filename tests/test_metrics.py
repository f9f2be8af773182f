"""Episode metrics: path length, SPL, success and aggregation."""

import math

import numpy as np
import pytest

from odg.eval.metrics import EpisodeMetrics, aggregate, compute_metrics, path_length, spl


def test_path_length():
    assert path_length([[0, 0], [3, 4], [3, 0]]) == pytest.approx(9.0)
    assert path_length([[1, 1]]) == 0.0
    assert path_length(np.zeros((0, 2))) == 0.0


def test_spl_hand_worked():
    assert spl(True, 5.0, 10.0) == pytest.approx(0.5)
    assert spl(True, 5.0, 5.0) == pytest.approx(1.0)
    assert spl(True, 5.0, 4.0) == pytest.approx(1.0)  # l / max(p, l)
    assert spl(False, 5.0, 5.0) == 0.0
    assert spl(True, 0.0, 0.0) == 1.0
    assert math.isnan(spl(True, float("inf"), 3.0))


def test_compute_metrics_and_aggregate():
    # 4 m east then 3 m north, ending 0.3 m short of the goal (4, 3.3)
    traj = [[0, 0], [2, 0], [4, 0], [4, 3]]
    m = compute_metrics(traj, (4.0, 3.3), collisions=2, shortest_path_m=5.0)
    assert isinstance(m, EpisodeMetrics)
    assert m.success and m.collided and m.collisions == 2
    assert m.closeness_m == pytest.approx(0.3)
    assert m.path_length_m == pytest.approx(7.0)
    assert m.spl == pytest.approx(5.0 / 7.0)
    miss = compute_metrics(traj, (4.0, 4.0), collisions=0, shortest_path_m=5.0)
    assert not miss.success and not miss.collided and miss.spl == 0.0 and miss.closeness_m == pytest.approx(1.0)
    edge = compute_metrics(traj, (4.0, 3.5), collisions=0, shortest_path_m=5.0)
    assert edge.success  # success radius 0.5 m is inclusive
    agg = aggregate([m, miss])
    assert agg["n"] == 2
    assert agg["success"] == pytest.approx(0.5) and agg["collided"] == pytest.approx(0.5)
    assert agg["spl"] == pytest.approx(2.5 / 7.0)
    assert agg["closeness_m"] == pytest.approx(0.65)
    assert m.to_dict()["spl"] == pytest.approx(5.0 / 7.0)
    with pytest.raises(ValueError, match="empty"):
        compute_metrics(np.zeros((0, 2)), (0, 0), 0, 1.0)
