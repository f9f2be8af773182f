"""Top-down occupancy grid M (paper §3.1): three states on a metric raster in the planar frame.

``grid[row, col]``: row indexes y, col indexes x; cell (0, 0) has its lower-left corner at
``origin_xy``; cell (r, c) covers ``[ox + c*res, ox + (c+1)*res) x [oy + r*res, oy + (r+1)*res)``.
Show it with ``plt.imshow(grid, origin="lower", extent=g.extent)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

FREE = 0
OCCUPIED = 1
UNKNOWN = -1


@dataclass
class OccupancyGrid:
    """Occupancy grid: ``grid`` int8 (FREE 0 / OCCUPIED 1 / UNKNOWN -1), ``origin_xy`` (m, corner
    of cell (0, 0)), ``resolution`` (m per cell)."""

    grid: np.ndarray
    origin_xy: tuple[float, float]
    resolution: float

    def __post_init__(self) -> None:
        self.grid = np.asarray(self.grid, dtype=np.int8)
        if self.grid.ndim != 2:
            raise ValueError(f"occupancy grid must be 2-D, got shape {self.grid.shape}")
        self.origin_xy = (float(self.origin_xy[0]), float(self.origin_xy[1]))
        self.resolution = float(self.resolution)
        if not self.resolution > 0:
            raise ValueError(f"resolution must be > 0, got {self.resolution}")

    @property
    def shape(self) -> tuple[int, int]:
        return self.grid.shape  # type: ignore[return-value]

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) for ``imshow(..., origin='lower', extent=...)``."""
        ox, oy = self.origin_xy
        rows, cols = self.shape
        return (ox, ox + cols * self.resolution, oy, oy + rows * self.resolution)

    def world_to_cell(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) int arrays of the cells holding planar points ``xy`` (..., 2); not clipped."""
        xy = np.asarray(xy, dtype=np.float64)
        col = np.floor((xy[..., 0] - self.origin_xy[0]) / self.resolution).astype(np.int64)
        row = np.floor((xy[..., 1] - self.origin_xy[1]) / self.resolution).astype(np.int64)
        return row, col

    def cell_to_world(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Planar centres (..., 2) of cells (rows, cols)."""
        rows = np.asarray(rows, dtype=np.float64)
        cols = np.asarray(cols, dtype=np.float64)
        x = self.origin_xy[0] + (cols + 0.5) * self.resolution
        y = self.origin_xy[1] + (rows + 0.5) * self.resolution
        return np.stack([x, y], axis=-1)

    def contains(self, xy: np.ndarray) -> np.ndarray | bool:
        """Whether planar points ``xy`` (..., 2) fall inside the grid."""
        row, col = self.world_to_cell(xy)
        inside = (row >= 0) & (row < self.shape[0]) & (col >= 0) & (col < self.shape[1])
        return bool(inside) if np.ndim(inside) == 0 else inside

    def save_npz(self, path: str | Path) -> None:
        np.savez_compressed(
            path,
            grid=self.grid,
            origin_xy=np.asarray(self.origin_xy, dtype=np.float64),
            resolution=np.float64(self.resolution),
        )

    @classmethod
    def load_npz(cls, path: str | Path) -> "OccupancyGrid":
        with np.load(path) as f:
            return cls(
                grid=f["grid"],
                origin_xy=tuple(f["origin_xy"].tolist()),
                resolution=float(f["resolution"]),
            )


def near_cells(mask: np.ndarray, cells: int) -> np.ndarray:
    """The cells within ``cells`` cells (a square: Chebyshev distance) of a True cell of ``mask``."""
    k = np.ones((2 * cells + 1, 2 * cells + 1), np.uint8)
    return cv2.dilate(np.asarray(mask, dtype=np.uint8), k).astype(bool)
