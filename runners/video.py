"""Draw a finished episode's video (and its Rerun recording) again from its run directory.

    python runners/video.py <episode_dir> [--out FILE.mp4] [--rerun] [--frame K --png FILE.png]

Needs the directory's ``episode.json`` and ``video_streams.npz`` (and ``map.npz`` for the
overhead panel), which a run with ``video=true`` (or ``logger=rerun``) writes: a record alone
holds no onboard RGB frames, BEV grids or policy samples. Without the streams it prints one
line naming what is missing and exits 2; rerun the episode with ``video=true`` (same config:
same result, the record is not changed). ``--rerun`` also writes ``episode.rrd``; ``--frame K
--png FILE`` writes frame K (0-based) as a still image instead of the video.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402
from odg.errors import OdgError  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("episode_dir", type=Path)
    ap.add_argument("--out", type=Path, default=None, help="video file (default: <episode_dir>/episode.mp4)")
    ap.add_argument("--rerun", action="store_true", help="also write <episode_dir>/episode.rrd")
    ap.add_argument("--frame", type=int, default=None, help="with --png: write only this frame (0-based)")
    ap.add_argument("--png", type=Path, default=None, help="with --frame: the still image to write")
    args = ap.parse_args(argv)
    with user_errors():
        from odg.eval.media import RRD_NAME, VIDEO_NAME, load_inputs

        record, grid, streams = load_inputs(args.episode_dir)  # one line naming what is missing
        if (args.frame is None) != (args.png is None):
            raise OdgError("--frame and --png go together")
        if args.png is not None:
            import imageio.v3 as iio

            from odg.render.episode_video import EpisodeFrames

            if not 0 <= args.frame < len(streams):
                raise OdgError(f"--frame {args.frame}: the episode has frames 0..{len(streams) - 1}")
            iio.imwrite(args.png, EpisodeFrames(record, grid, streams).render(args.frame))
            print(f"[video] {args.png}: frame {args.frame} of {len(streams)}")
            return 0
        from odg.render.episode_video import write_video

        v = write_video(args.out or args.episode_dir / VIDEO_NAME, record, grid, streams)
        print(f"[video] {v.path}: {v.frames} frames {v.width}x{v.height} at {v.fps:g} fps, "
              f"render {v.render_ms_per_frame:.1f} ms/frame, {v.total_s:.1f} s in all")
        if args.rerun:
            from odg.render.rerun_log import write_rrd

            r = write_rrd(args.episode_dir / RRD_NAME, record, grid, streams)
            print(f"[rerun] {r.path}: {r.steps} steps in {r.total_s:.1f} s (view: rerun {r.path})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
