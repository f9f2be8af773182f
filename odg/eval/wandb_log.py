"""Optional wandb logging (``logger=wandb``): config, metrics and the trajectory image.

Offline unless ``WANDB_MODE=online``; files under the run directory, never the repo root. If
wandb cannot start, the run goes on with local records only and says so once.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

_warned = False

SCALARS = ("success", "closeness_m", "collided", "collisions", "spl", "path_length_m", "shortest_path_m",
           "steps", "sim_time_s", "wall_time_s")


def _warn_once(msg: str) -> None:
    global _warned
    if not _warned:
        print(f"warning: {msg}; records stay local", file=sys.stderr, flush=True)
        _warned = True


def log_episode(cfg: DictConfig, rec: dict, out_dir: Path) -> bool:
    """Log one episode as a wandb run; False (after one warning) when wandb is unavailable."""
    mode = os.environ.get("WANDB_MODE") or str(cfg.logger.get("mode", "offline"))
    if mode == "disabled":
        return False
    try:
        import wandb

        run = wandb.init(
            project=str(cfg.logger.get("project", "odg")),
            group=str(cfg.get("sweep_name", "single")),
            name=f"{rec['method']}-{rec['env']}-p{rec['path']}-s{rec['seed']}",
            dir=str(out_dir), mode=mode, reinit="finish_previous",
            config=OmegaConf.to_container(cfg, resolve=True),
        )
        run.log({k: rec[k] for k in SCALARS})
        png = out_dir / "trajectory.png"
        if png.exists():
            run.log({"trajectory": wandb.Image(str(png))})
        run.summary.update({k: rec[k] for k in SCALARS})
        run.finish()
        return True
    except Exception as e:  # noqa: BLE001 - any wandb failure must not lose the episode
        _warn_once(f"wandb unavailable ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})")
        return False
