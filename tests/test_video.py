"""video=true and logger=rerun: a real short episode's mp4 and .rrd, redrawing from disk, and the
observer hook that feeds them (off by default, and it never changes the episode)."""

from __future__ import annotations

import importlib.util
import json
import shutil

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from conftest import ROOT


def _compose(*overrides):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def _frames(path) -> list[np.ndarray]:
    import imageio.v2 as imageio

    with imageio.get_reader(path) as r:
        return [np.asarray(f) for f in r]


def _runner():
    spec = importlib.util.spec_from_file_location("video_runner", ROOT / "runners" / "video.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def episode_dir(tmp_path_factory, tiny_checkpoint):
    """One real 3 s odg_full episode on noobs with video=true and logger=rerun (the tiny
    checkpoint of the NoMaD tree, eager engine: the video does not care how well or how fast the
    policy drives, and neither needs tracing)."""
    import run as run_module

    d = tmp_path_factory.mktemp("video_episode")
    cfg = _compose("method=odg_full", "env=noobs", "episode.time_budget_s=3", "video=true", "logger=rerun",
                   "plot=false", f"policy.checkpoint={tiny_checkpoint}", "policy.engine=eager")
    rec = run_module.run(cfg, d)
    assert rec["steps"] == 12  # 3 s at 4 Hz, the goal is further than that
    return d


def test_video_has_one_frame_per_control_step_showing_what_the_robot_saw(episode_dir):
    from odg.analysis.episode_video import SIZE_PX, EpisodeFrames
    from odg.analysis.video_streams import VideoStreams
    from odg.mapping.grid import OccupancyGrid

    rec = json.loads((episode_dir / "episode.json").read_text())
    frames = _frames(episode_dir / "episode.mp4")
    assert len(frames) == rec["steps"] == len(rec["log"]["cmd"])
    assert frames[0].shape == (SIZE_PX[1], SIZE_PX[0], 3)
    streams = VideoStreams.load(episode_dir / "video_streams.npz")
    assert len(streams) == rec["steps"]
    np.testing.assert_allclose(streams.pose, np.asarray(rec["trajectory"])[:-1], atol=1e-9)  # pose at the frame
    np.testing.assert_allclose(streams.cmd, np.asarray(rec["log"]["cmd"]), atol=1e-6)
    assert streams.positions_m.shape[1:] == (8, 8, 2) and streams.fan_headings.shape[1] == 37
    # every panel has content (a blank panel has ~zero variance), and the picture changes over time
    w = SIZE_PX[0] // 3
    for k in range(3):
        assert frames[6][60:330, k * w:(k + 1) * w].std() > 20, f"panel {k} blank"
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 1.0
    # panel (a) is the onboard frame of that step: the decoded pixels match it, not another step's
    box = EpisodeFrames(rec, OccupancyGrid.load_npz(episode_dir / "map.npz"), streams)._rgb
    for i in (0, len(frames) - 1):
        shown = frames[i][box.box[0], box.box[1]].astype(float)
        own = streams.rgb[i][box.ri, box.ci].astype(float)
        other = streams.rgb[len(frames) - 1 - i][box.ri, box.ci].astype(float)
        assert np.abs(shown - own).mean() < 6.0  # H.264 loss only
        assert np.abs(shown - own).mean() < np.abs(shown - other).mean()


def test_rerun_recording_holds_the_streams_on_the_step_timeline(episode_dir):
    from rerun.chunk import RrdReader

    from odg.eval.rerun_log import ENTITIES

    rec = json.loads((episode_dir / "episode.json").read_text())
    reader = RrdReader(episode_dir / "episode.rrd")
    assert [s.recording_id for s in reader.recordings()] == ["odg_full-noobs-p1-s0"]
    rows, timelines = {}, set()
    for chunk in reader.stream():
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
        timelines |= set(chunk.timeline_names)
    assert {"/" + e for e in ENTITIES} <= set(rows)
    assert rows["/camera/rgb"] == rows["/world/robot"] == rec["steps"]  # one per control step
    assert rows["/world/map"] == 1  # static
    assert {"step", "sim_time"} <= timelines


def test_runner_without_streams_says_what_is_missing_in_one_line(episode_dir, tmp_path, capsys):
    d = tmp_path / "plain"
    d.mkdir()
    for name in ("episode.json", "map.npz"):
        shutil.copy(episode_dir / name, d / name)
    with pytest.raises(SystemExit) as e:
        _runner().main([str(d)])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "video_streams.npz" in err[0] and "video=true" in err[0], err
    assert not (d / "episode.mp4").exists()


def test_runner_redraws_the_same_video_from_disk(episode_dir, tmp_path):
    out = tmp_path / "again.mp4"
    assert _runner().main([str(episode_dir), "--out", str(out)]) == 0
    again, first = _frames(out), _frames(episode_dir / "episode.mp4")
    assert len(again) == len(first)
    assert all(np.array_equal(a, b) for a, b in zip(again, first))  # drawing from the npz is deterministic


def test_observer_is_off_by_default_and_never_changes_the_episode(tiny_conf_dir, tiny_checkpoint):
    from odg.eval.capture import StreamCapture
    from odg.eval.episode import prepare_scene, run_episode
    from odg.eval.media import MediaRequest
    from odg.factory import build_parts, load_policy

    cfg = _compose(f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny", f"policy.checkpoint={tiny_checkpoint}",
                   "method=odg_full", "episode.time_budget_s=1.0", "policy.engine=eager")
    assert MediaRequest.of(cfg).capture(None) is None  # video=false, logger=local: no observer at all
    parts = build_parts(cfg)
    policy = load_policy(cfg, parts.robot, parts.settings.rate_hz)
    runs = []
    for cap in (None, StreamCapture(bev=parts.bev, robot_radius=parts.robot.radius)):
        scene = prepare_scene(parts.layout, 1, planner=parts.planner, segmenter=parts.segmenter, mapper=parts.mapper,
                              robot=parts.robot, camera=parts.camera)
        try:
            runs.append(run_episode(scene, policy, parts.guidance, parts.selector, parts.settings, seed=0,
                                    bev=parts.bev, execution=parts.execution, observer=cap))
        finally:
            scene.world.close()
    assert np.array_equal(runs[0].trajectory, runs[1].trajectory)
    assert runs[0].log == runs[1].log
    assert len(cap) == runs[1].steps == 4


def test_video_keys_change_neither_the_hash_nor_the_run_name():
    from odg.config import config_hash
    from odg.schema import ConfigError, validate_config

    plain, video = _compose(), _compose("video=true", "logger=rerun")
    assert config_hash(plain) == config_hash(video)
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        hc = compose("config", overrides=["video=true"], return_hydra_config=True).hydra
    assert "video" in hc.job.config.override_dirname.exclude_keys
    with pytest.raises(ConfigError, match="video"):
        validate_config(_compose("video=3"))


def test_a_missing_video_package_fails_before_the_episode_in_one_line(monkeypatch):
    import importlib.util

    from odg.errors import OdgError
    from odg.eval.media import MediaRequest

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda m, *a: None if m == "imageio_ffmpeg" else real(m, *a))
    with pytest.raises(OdgError, match="pip install imageio imageio-ffmpeg"):
        MediaRequest.of(_compose("video=true"))
    assert MediaRequest.of(_compose()) == MediaRequest()  # nothing wanted: nothing checked
