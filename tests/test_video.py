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
    from odg.render.episode_video import SIZE_PX, EpisodeFrames
    from odg.render.video_streams import VideoStreams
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

    from odg.render.rerun_log import ENTITIES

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
    from odg.eval.episode import ignore_step, run_episode
    from odg.eval.media import MediaRequest
    from odg.factory import build_method, build_parts

    cfg = _compose(f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny", f"policy.checkpoint={tiny_checkpoint}",
                   "method=odg_full", "episode.time_budget_s=1.0", "policy.engine=eager")
    req = MediaRequest.of(cfg)
    assert req.capture(None) is None and req.observer(None) is ignore_step  # video=false, logger=local: no-op
    parts = build_parts(cfg)
    runs = []
    for cap in (ignore_step, StreamCapture(bev=parts.bev, robot_radius=parts.robot.radius)):
        scene = parts.scene(1)
        try:
            runs.append(run_episode(scene, build_method(cfg, parts), parts.settings, seed=0, observer=cap))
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


@pytest.fixture(scope="module")
def dynamic_episode_dir(tmp_path_factory, tiny_checkpoint):
    """A real 5 s odg_full episode on randobs_dynamic path 1 (video=true, logger=rerun, tiny
    checkpoint): its person is triggered at the start and walks from step 16 on."""
    import run as run_module

    d = tmp_path_factory.mktemp("video_dynamic")
    cfg = _compose("method=odg_full", "env=randobs_dynamic", "path=1", "episode.time_budget_s=5", "video=true",
                   "logger=rerun", "plot=false", f"policy.checkpoint={tiny_checkpoint}", "policy.engine=eager")
    rec = run_module.run(cfg, d)
    assert rec["steps"] == 20 and len(rec["moving_obstacles"]) == 1
    return d


def _schedule_xy(m: dict, t_s: np.ndarray) -> np.ndarray:
    """Where the record's mover was at ``t_s`` (odg.sim.movers.Mover.position from its record)."""
    s, e = np.asarray(m["start_xy"]), np.asarray(m["end_xy"])
    length = np.linalg.norm(e - s)
    walked = np.clip((t_s - m["start_t_s"]) * m["speed"], 0.0, length) if m["start_t_s"] is not None else 0 * t_s
    return s + walked[:, None] * (e - s) / length


def test_streams_hold_each_mover_where_it_was_when_the_frame_was_taken(dynamic_episode_dir):
    from odg.render.video_streams import VideoStreams

    rec = json.loads((dynamic_episode_dir / "episode.json").read_text())
    m = rec["moving_obstacles"][0]
    s = VideoStreams.load(dynamic_episode_dir / "video_streams.npz")
    assert s.movers_xy.shape == (rec["steps"], 1, 2)
    np.testing.assert_allclose(s.mover_radius, [m["radius"]])
    np.testing.assert_allclose(s.movers_xy[0, 0], m["start_xy"], atol=1e-12)  # step 1: standing at its start
    t = np.arange(rec["steps"]) / s.rate_hz  # the frame times
    np.testing.assert_allclose(s.movers_xy[:, 0], _schedule_xy(m, t), atol=1e-3)  # start_t_s is rounded to 0.1 ms
    assert np.linalg.norm(s.movers_xy[-1, 0] - m["start_xy"]) > 2 * m["radius"]  # it walked off its start disc


def test_panel_c_draws_the_mover_as_a_disc_where_it_is_and_old_streams_still_render(dynamic_episode_dir, tmp_path):
    from odg.render.episode_video import EpisodeFrames
    from odg.render.trajectories import MOVER_COLOR
    from odg.render.video_streams import VideoStreams
    from odg.mapping.grid import OccupancyGrid

    rec = json.loads((dynamic_episode_dir / "episode.json").read_text())
    grid = OccupancyGrid.load_npz(dynamic_episode_dir / "map.npz")
    s = VideoStreams.load(dynamic_episode_dir / "video_streams.npz")
    color = np.array([int(MOVER_COLOR[k:k + 2], 16) for k in (1, 3, 5)])

    def share_of_mover_color(frames, i, xy):
        """Share of the pixels within half the mover's radius of ``xy`` in panel (c) of frame ``i``."""
        img = frames.render(i).astype(int)
        ax = frames.fig.axes[2]
        cx, cy = ax.transData.transform(xy)
        rpx = 0.5 * (ax.transData.transform((xy[0] + s.mover_radius[0], xy[1]))[0] - cx)
        rows, cols = np.mgrid[: img.shape[0], : img.shape[1]]
        disc = np.hypot(cols + 0.5 - cx, img.shape[0] - (rows + 0.5) - cy) <= rpx
        return float((np.abs(img[disc] - color).max(axis=1) <= 8).mean())

    frames = EpisodeFrames(rec, grid, s)
    assert "moving obstacle" in [t.get_text() for t in frames.fig.legends[0].get_texts()]
    first, last = s.movers_xy[0, 0], s.movers_xy[-1, 0]
    assert share_of_mover_color(frames, 0, first) > 0.6  # at its start on the first frame ...
    assert share_of_mover_color(frames, len(s) - 1, last) > 0.6  # ... where it walked to on the last
    assert share_of_mover_color(frames, len(s) - 1, first) == 0.0  # ... and no longer at its start
    # a streams file written before the movers were kept renders, without them
    old = tmp_path / "old_streams.npz"
    with np.load(dynamic_episode_dir / "video_streams.npz") as z:
        np.savez(old, **{k: z[k] for k in z.files if k not in ("movers_xy", "mover_radius")})
    s_old = VideoStreams.load(old)
    assert s_old.movers_xy.shape == (len(s), 0, 2) and s_old.mover_radius.shape == (0,)
    frames_old = EpisodeFrames(rec, grid, s_old)
    assert "moving obstacle" not in [t.get_text() for t in frames_old.fig.legends[0].get_texts()]
    assert share_of_mover_color(frames_old, 0, first) == 0.0


def test_rerun_logs_the_movers_per_step_only_where_there_are_movers(dynamic_episode_dir, episode_dir):
    from rerun.chunk import RrdReader

    def rows(d):
        out = {}
        for chunk in RrdReader(d / "episode.rrd").stream():
            out[chunk.entity_path] = out.get(chunk.entity_path, 0) + chunk.num_rows
        return out

    rec = json.loads((dynamic_episode_dir / "episode.json").read_text())
    assert rows(dynamic_episode_dir)["/world/movers"] == rec["steps"]
    assert "/world/movers" not in rows(episode_dir)  # noobs: none
