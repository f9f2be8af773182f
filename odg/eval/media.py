"""An episode's optional media: ``video=true`` writes ``episode.mp4``, ``logger=rerun`` writes
``episode.rrd``; both are drawn after the episode from ``video_streams.npz``, which the loop's
observer (:class:`~odg.eval.capture.StreamCapture`) filled and which is kept beside the record so
either can be drawn again from disk (``runners/video.py <episode_dir>``).

Neither key changes the episode or its config hash (``odg/config.py``): a finished episode is
not run again for them unless its streams are missing (it then runs again, with the same
result, to capture them).
"""

from __future__ import annotations

import json
import shlex
from dataclasses import dataclass
from pathlib import Path

from odg.render.video_streams import STREAMS_NAME, VideoStreams
from odg.errors import OdgError
from odg.eval.records import RECORD_NAME

VIDEO_NAME = "episode.mp4"
RRD_NAME = "episode.rrd"
MAP_NAME = "map.npz"


@dataclass(frozen=True)
class MediaRequest:
    video: bool = False
    rerun: bool = False

    @classmethod
    def of(cls, cfg) -> "MediaRequest":
        """From ``video`` and ``logger.rerun``; a missing package fails here, before the episode runs."""
        logger = cfg.get("logger") or {}
        req = cls(video=bool(cfg.get("video", False)), rerun=bool(logger.get("rerun", False)))
        req.check_packages()
        return req

    def check_packages(self) -> None:
        from importlib.util import find_spec

        need = [(m, pip) for on, m, pip in ((self.video, "imageio_ffmpeg", "imageio imageio-ffmpeg"),
                                            (self.rerun, "rerun", "rerun-sdk")) if on and find_spec(m) is None]
        if need:
            what = "video=true" if need[0][0] == "imageio_ffmpeg" else "logger=rerun"
            raise OdgError(f"{what} needs the Python package {need[0][0]}: pip install {need[0][1]}")

    @property
    def wanted(self) -> bool:
        return self.video or self.rerun

    def names(self) -> list[str]:
        return [n for n, on in ((VIDEO_NAME, self.video), (RRD_NAME, self.rerun)) if on]

    def capture(self, parts):
        """The loop's observer (None when nothing is wanted: the loop runs exactly as without)."""
        if not self.wanted:
            return None
        from odg.eval.capture import StreamCapture

        return StreamCapture(bev=parts.bev, robot_radius=parts.robot.radius, rate_hz=parts.settings.rate_hz)

    def observer(self, parts):
        """:meth:`capture`'s observer, or the loop's no-op one when nothing is wanted."""
        from odg.eval.episode import ignore_step

        return self.capture(parts) if self.wanted else ignore_step

    def write(self, out_dir: Path, record: dict, grid, streams: VideoStreams, save_streams: bool = True) -> list[str]:
        """Write the wanted media (and the streams) into ``out_dir``; one summary line each."""
        out_dir = Path(out_dir)
        lines = []
        if save_streams:
            p = streams.save(out_dir / STREAMS_NAME)
            lines.append(f"[video] {p.name}: {len(streams)} steps, {p.stat().st_size / 1e3:.0f} kB")
        if self.video:
            from odg.render.episode_video import write_video

            v = write_video(out_dir / VIDEO_NAME, record, grid, streams)
            lines.append(f"[video] {v.path.name}: {v.frames} frames {v.width}x{v.height} at {v.fps:g} fps, "
                         f"render {v.render_ms_per_frame:.1f} ms/frame, {v.total_s:.1f} s in all")
        if self.rerun:
            from odg.render.rerun_log import write_rrd

            r = write_rrd(out_dir / RRD_NAME, record, grid, streams)
            lines.append(f"[rerun] {r.path.name}: {r.steps} steps, {r.path.stat().st_size / 1e3:.0f} kB in "
                         f"{r.total_s:.1f} s (view: rerun {shlex.quote(str(r.path))})")
        return lines

    def complete_from_disk(self, out_dir: Path, record: dict) -> list[str] | None:
        """For a finished episode: the wanted media, drawn from its saved streams where missing
        (their summary lines), or None when the streams are missing too (run the episode)."""
        out_dir = Path(out_dir)
        if all((out_dir / n).is_file() for n in self.names()):
            return []
        if not (out_dir / STREAMS_NAME).is_file():
            print(f"[video] done before without {STREAMS_NAME}: running the episode again to capture it", flush=True)
            return None
        todo = MediaRequest(video=self.video and not (out_dir / VIDEO_NAME).is_file(),
                            rerun=self.rerun and not (out_dir / RRD_NAME).is_file())
        return todo.write(out_dir, record, _grid(out_dir), VideoStreams.load(out_dir / STREAMS_NAME),
                          save_streams=False)


def _grid(out_dir: Path):
    from odg.mapping.grid import OccupancyGrid

    p = Path(out_dir) / MAP_NAME
    return OccupancyGrid.load_npz(p) if p.is_file() else None


def load_inputs(episode_dir: str | Path) -> tuple[dict, object, VideoStreams]:
    """Record, overhead grid (None without map.npz) and streams of a finished episode, or a
    one-line :class:`OdgError` naming what is missing and how to get it."""
    d = Path(episode_dir)
    if not d.is_dir():
        raise OdgError(f"{d}: not a directory (give an episode's run dir, the one holding {RECORD_NAME})")
    try:
        record = json.loads((d / RECORD_NAME).read_text())
    except (OSError, ValueError):
        raise OdgError(f"{d}: no readable {RECORD_NAME} (not a finished episode)") from None
    sp = d / STREAMS_NAME
    if not sp.is_file():
        raise OdgError(f"{d}: no {STREAMS_NAME}: {RECORD_NAME} holds no onboard RGB frames, BEV grids or policy "
                       f"samples, which the video needs; rerun the episode with video=true{_rerun_hint(d)}")
    try:
        streams = VideoStreams.load(sp)
    except (OSError, ValueError, KeyError) as e:
        raise OdgError(f"{sp}: unreadable ({str(e).splitlines()[0] if str(e) else type(e).__name__}); rerun the "
                       f"episode with video=true") from None
    return record, _grid(d), streams


def _rerun_hint(d: Path) -> str:
    """``: python run.py <its overrides> video=true hydra.run.dir=<d>`` from Hydra's own
    ``.hydra/overrides.yaml`` (same config hash: the record is kept, the streams are added)."""

    import yaml

    try:
        overrides = [str(o) for o in yaml.safe_load((d / ".hydra" / "overrides.yaml").read_text()) or []]
    except (OSError, yaml.YAMLError, TypeError):
        return ""
    keep = [o for o in overrides if not o.lstrip("+").startswith(("video=", "hydra.run.dir="))]
    return ": python run.py " + " ".join(shlex.quote(o) for o in [*keep, "video=true", f"hydra.run.dir={d}"])
