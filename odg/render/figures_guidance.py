"""Paper Fig. 5 (samples before/after direction guidance) and Fig. 7 (a traversability
selection case), drawn from arrays. :mod:`odg.eval.replay` re-creates those arrays from an
episode record (it rebuilds the scene and re-runs the policy, so it lives with the loop).
"""

from __future__ import annotations

import math

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

if TYPE_CHECKING:
    from odg.mapping.bev import BEVGrid


def _figure(size=(5.5, 5.0)) -> Figure:
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig


def guidance_samples_figure(unguided_m: np.ndarray, guided_m: np.ndarray, d_hat: np.ndarray, title: str = "") -> Figure:
    """Fig. 5: sample fans (S, T, 2) in the body frame (x forward, y left), plotted with x up."""
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    for i, p in enumerate(unguided_m):
        q = np.vstack([[0, 0], p])
        ax.plot(-q[:, 1], q[:, 0], color="0.6", lw=1.2, label="unguided samples" if i == 0 else None)
    for i, p in enumerate(guided_m):
        q = np.vstack([[0, 0], p])
        ax.plot(-q[:, 1], q[:, 0], color="tab:red", lw=1.2, label="direction-guided samples" if i == 0 else None)
    r = 0.9 * max(0.3, float(np.abs(np.concatenate([unguided_m, guided_m])).max()))
    ax.annotate("", xy=(-d_hat[1] * r, d_hat[0] * r), xytext=(0, 0),
                arrowprops=dict(arrowstyle="-|>", color="tab:blue", lw=2))
    ax.plot([], [], color="tab:blue", lw=2, label=r"desired direction $\hat{d}$")
    ax.plot(0, 0, "ko", ms=6)
    ax.set_aspect("equal")
    ax.set_xlabel("lateral  -y [m] (right)")
    ax.set_ylabel("forward x [m]")
    ax.set_title(title or "Samples before and after direction guidance (body frame)", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def selection_figure(bev: "BEVGrid", d_hat: np.ndarray, selected: np.ndarray, admissible: np.ndarray,
                     headings: np.ndarray, title: str = "") -> Figure:
    """Fig. 7: BEV map (free green, obstacle red, unknown black) with the desired (white) and
    the selected (yellow) direction; admissible candidates drawn thin."""
    fig = _figure((5.5, 5.5))
    ax = fig.add_subplot(1, 1, 1)
    img = np.select([bev.states == 0, bev.states == 1], [1, 2], 0)
    x0, x1, y0, y1 = bev.extent
    # body x forward drawn upwards, y left drawn leftwards: transpose, then mirror the y axis
    ax.imshow(img.T[:, ::-1], origin="lower", extent=(-y1, -y0, x0, x1),
              cmap=ListedColormap(["black", "tab:green", "tab:red"]), vmin=0, vmax=2, interpolation="nearest")
    for h, ok in zip(headings, admissible):
        if ok:
            ax.plot([0, -1.2 * math.sin(h)], [0, 1.2 * math.cos(h)], color="w", lw=0.4, alpha=0.5)
    for vec, col, lab in ((d_hat, "white", r"desired $\hat{d}$"), (selected, "gold", r"selected $\hat{d}_{trav}$")):
        ax.annotate("", xy=(-vec[1] * 1.5, vec[0] * 1.5), xytext=(0, 0),
                    arrowprops=dict(arrowstyle="-|>", color=col, lw=2.5))
        ax.plot([], [], color=col, lw=2.5, label=lab)
    ax.plot(0, 0, "o", color="w", ms=6)
    ax.set_xlim(-2.5, 2.5)
    ax.set_ylim(-0.5, 3.0)
    ax.set_xlabel("lateral -y [m] (right)")
    ax.set_ylabel("forward x [m]")
    ax.set_title(title or "Traversability-based direction selection", fontsize=10)
    leg = ax.legend(fontsize=8, loc="upper right", facecolor="0.3", labelcolor="w")
    leg.get_frame().set_alpha(0.8)
    fig.tight_layout()
    return fig
