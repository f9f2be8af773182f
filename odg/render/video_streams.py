"""Per-control-step arrays an episode video (and its Rerun recording) is drawn from.

An episode record (``episode.json``) holds the trajectory and the per-step directions, but not
what the robot saw or what the policy proposed. With ``video=true`` (or ``logger=rerun``) the
loop's observer (:class:`odg.eval.capture.StreamCapture`) keeps those per step and they are
saved as ``video_streams.npz`` beside the record, so a video can be drawn again from disk
(``runners/video.py``) without re-running the simulation. Arrays (N control steps):

=================  =================  ==========================================================
``rgb``            (N, H, W, 3) u8    onboard RGB frame the step acted on
``bev``            (N, R, C) i8       BEV traversability states (FREE 0, OBSTACLE 1, UNKNOWN -1)
``bev_origin_xy``  (2,) f8            body-frame corner of BEV cell (0, 0); ``bev_resolution``
``positions_m``    (N, S, T, 2) f4    the policy's S sampled trajectories (body frame, metres)
``sample``         (N,) i4            the executed sample; ``waypoint`` (N, 2): its PD waypoint
``d_hat``          (N, 2) f4          desired direction d̂; ``direction`` (N, 2): selected d̂_trav
``fan_headings``   (N, J) f4          candidate headings of the selector (body frame, rad);
                                      ``fan_admissible`` (N, J) bool; J = 0 without a selector
``pose``           (N, 3) f8          true pose (x, y, yaw) when the frame was taken;
                                      ``odom`` (N, 3): the odometry pose the step used
``active``         (N, 2) f8          active waypoint of the global path (world)
``cmd``            (N, 2) f4          (v, w) command
``path_id``        (N,) i4            index of the global path followed: ``paths`` (M, 2)
                                      stacked, path m is ``paths[path_start[m]:path_start[m+1]]``
``rate_hz``        ()                 control rate (the video's frame rate)
``movers_xy``      (N, K, 2) f8       true floor position of each moving obstacle when the frame
                                      was taken (odg/sim/movers.py); ``mover_radius`` (K,) f4;
                                      K = 0 without movers (and in files written before them)
=================  =================  ==========================================================
"""

from __future__ import annotations

import os
from dataclasses import MISSING, dataclass, fields
from pathlib import Path

import numpy as np

STREAMS_NAME = "video_streams.npz"


@dataclass
class VideoStreams:
    rgb: np.ndarray
    bev: np.ndarray
    bev_origin_xy: np.ndarray
    bev_resolution: float
    positions_m: np.ndarray
    sample: np.ndarray
    waypoint: np.ndarray
    d_hat: np.ndarray
    direction: np.ndarray
    fan_headings: np.ndarray
    fan_admissible: np.ndarray
    pose: np.ndarray
    odom: np.ndarray
    active: np.ndarray
    cmd: np.ndarray
    path_id: np.ndarray
    paths: np.ndarray
    path_start: np.ndarray
    rate_hz: float
    movers_xy: np.ndarray | None = None  # None: (N, 0, 2)
    mover_radius: np.ndarray | None = None  # None: (0,)

    def __post_init__(self) -> None:
        if self.movers_xy is None:
            self.movers_xy = np.zeros((len(self.rgb), 0, 2))
        if self.mover_radius is None:
            self.mover_radius = np.zeros(0, np.float32)

    def __len__(self) -> int:
        return int(len(self.rgb))

    def path(self, step: int) -> np.ndarray:
        """(P, 2) global path followed at ``step`` (0-based)."""
        m = int(self.path_id[step])
        return self.paths[self.path_start[m]:self.path_start[m + 1]]

    def save(self, path: str | Path) -> Path:
        """Compressed npz, written to a temp name and renamed (never half a file)."""
        path = Path(path)
        tmp = path.with_name(f".{path.stem}.tmp.npz")
        np.savez_compressed(tmp, **{f.name: np.asarray(getattr(self, f.name)) for f in fields(self)})
        os.replace(tmp, path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "VideoStreams":
        with np.load(path) as z:
            missing = [f.name for f in fields(cls) if f.name not in z.files and f.default is MISSING]
            if missing:
                raise ValueError(f"{path}: not a video-streams file (no {', '.join(missing)})")
            vals = {f.name: z[f.name] for f in fields(cls) if f.name in z.files}  # optional: newer keys
        vals["bev_resolution"] = float(vals["bev_resolution"])
        vals["rate_hz"] = float(vals["rate_hz"])
        return cls(**vals)
