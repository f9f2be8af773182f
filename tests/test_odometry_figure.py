"""The odometry-noise sweep: its config, distinct sweep dirs, aggregation and the figure runner."""

from __future__ import annotations

import itertools
import json
import math

import pandas as pd
import pytest
import yaml
from hydra import compose, initialize_config_dir

from conftest import ROOT, run_main
from odg.config import safe_dirname
from odg.errors import OdgError
from odg.analysis.odometry_sweep import AGG_COLUMNS, aggregate, figure, noise_level

SWEEP = yaml.safe_load((ROOT / "conf" / "sweep" / "odometry_noise.yaml").read_text())


def _rec(method, k, success, clo, path=1, seed=0, knob=True):
    cfg = {"episode": {"odometry_noise": {"trans_frac_std": k, "rot_frac_std": k, "yaw_drift_std": k}}}
    if knob:
        cfg["odometry_noise_level"] = k
    return {"method": method, "env": "randobs", "path": path, "seed": seed, "success": success,
            "closeness_m": clo, "collided": False, "spl": float(success), "config": cfg, "complete": True}


def synthetic() -> list[dict]:
    recs = []
    for m, base in (("nomad", 1.0), ("odg_full", 0.2)):
        for k in (0.0, 0.02, 0.05, 0.1):
            for i, (p, s) in enumerate(itertools.product((1, 2, 3), (0, 1))):
                clo = base + 10 * k + 0.01 * i
                recs.append(_rec(m, k, clo < 0.5, clo, p, s))
    return recs


def test_sweep_covers_the_methods_three_paths_two_seeds_and_four_levels():
    p = SWEEP["hydra"]["sweeper"]["params"]
    assert p["method"].split(",") == ["navidiffusor", "odg_noca", "odg_full", "odg_plus"]  # docs/results/odometry_noise
    assert p["env"] == "randobs" and p["path"] == "1,2,3" and p["seed"] == "0,1"
    levels = [float(v) for v in str(p["odometry_noise_level"]).split(",")]
    assert len(levels) >= 4 and levels[0] == 0.0 and levels == sorted(levels)


def test_the_knob_sets_all_three_noise_stds():
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["+sweep=odometry_noise", "odometry_noise_level=0.05"])
        plain = compose("config")
    n = cfg.episode.odometry_noise
    assert (n.trans_frac_std, n.rot_frac_std, n.yaw_drift_std) == (0.05, 0.05, 0.05)
    assert cfg.sweep_name == "odometry_noise"
    assert plain.episode.odometry_noise.trans_frac_std == 0.0 and "odometry_noise_level" not in plain


def test_sweep_subdirs_are_distinct_and_name_the_level():
    from hydra._internal.config_loader_impl import get_overrides_dirname
    from hydra.core.override_parser.overrides_parser import OverridesParser

    od = yaml.safe_load((ROOT / "conf" / "config.yaml").read_text())["hydra"]["job"]["config"]["override_dirname"]
    params = SWEEP["hydra"]["sweeper"]["params"]
    keys = list(params)
    parser = OverridesParser.create()
    names = set()
    for combo in itertools.product(*(str(params[k]).split(",") for k in keys)):
        line = ["+sweep=odometry_noise", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
                *(f"{k}={v}" for k, v in zip(keys, combo))]
        name = safe_dirname(get_overrides_dirname(parser.parse_overrides(line), od["exclude_keys"],
                                                  od["item_sep"], od["kv_sep"]))
        assert f"odometry_noise_level={combo[keys.index('odometry_noise_level')]}" in name
        assert "sweep" not in name and "launcher" not in name
        names.add(name)
    assert len(names) == math.prod(len(str(v).split(",")) for v in params.values()) == 96


def test_aggregate_means_and_standard_errors():
    agg = aggregate(synthetic())
    assert tuple(agg.columns) == AGG_COLUMNS
    assert list(agg.method.unique()) == ["nomad", "odg_full"]  # paper order
    assert list(agg[agg.method == "odg_full"].noise_level) == [0.0, 0.02, 0.05, 0.1]
    row = agg[(agg.method == "odg_full") & (agg.noise_level == 0.02)].iloc[0]
    clo = [0.2 + 0.2 + 0.01 * i for i in range(6)]
    assert row.n == 6 and row.closeness_m == pytest.approx(sum(clo) / 6)
    assert row.closeness_se == pytest.approx(pd.Series(clo).std(ddof=1) / math.sqrt(6))
    assert row.SR == 1.0 and row.SR_se == 0.0
    row = agg[(agg.method == "odg_full") & (agg.noise_level == 0.05)].iloc[0]  # 0.70 .. 0.75: all fail
    assert row.SR == 0.0
    half = aggregate([_rec("nomad", 0.0, True, 0.1), _rec("nomad", 0.0, False, 0.9)]).iloc[0]
    assert half.SR == 0.5 and half.SR_se == pytest.approx(math.sqrt(0.25 / 2))
    one = aggregate([_rec("nomad", 0.1, True, 0.3)]).iloc[0]
    assert one.closeness_se == 0.0


def test_level_falls_back_to_the_noise_std_and_records_without_one_fail_in_one_line():
    assert noise_level(_rec("nomad", 0.05, True, 0.1, knob=False)) == 0.05
    assert math.isnan(noise_level({"method": "nomad", "config": {}}))
    with pytest.raises(OdgError, match="odometry noise level"):
        aggregate([{"method": "nomad", "success": True, "closeness_m": 0.1, "config": {}}])


def test_figure_has_two_panels_with_one_line_per_method():
    fig = figure(aggregate(synthetic()))
    axes = fig.get_axes()
    assert len(axes) == 2
    assert len(axes[0].get_legend().get_texts()) == 2 and len(axes[1].lines) >= 2


def test_runner_writes_png_and_csv(tmp_path):
    sweep = tmp_path / "odometry_noise"
    for i, r in enumerate(synthetic()):
        d = sweep / f"job{i:03d}"
        d.mkdir(parents=True)
        (d / "episode.json").write_text(json.dumps(r))
    r = run_main(["runners/odometry_figure.py", str(sweep)])
    assert r.returncode == 0, r.stderr
    assert (sweep / "odometry_noise.png").stat().st_size > 10_000
    csv = pd.read_csv(sweep / "odometry_noise.csv")
    assert tuple(csv.columns) == AGG_COLUMNS and len(csv) == 8
    bad = run_main(["runners/odometry_figure.py", str(tmp_path / "missing")])
    assert bad.returncode == 2 and "does not exist" in bad.stderr and "Traceback" not in bad.stderr
