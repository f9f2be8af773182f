"""Train the sim NoMaD checkpoint (resumable) and write its training-curve figure.

    python runners/make_dataset.py --rooms 64          # once: data/sim_dataset.npz
    python runners/train_policy.py max_minutes=45      # rerun the same command to resume

Config: conf/train.yaml. The EMA weights are exported (fp16, official plain state dict + sidecar)
to ``export`` (conf/train.yaml: under checkpoints/, never into the package) at every save.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import hydra  # noqa: E402
from omegaconf import DictConfig, OmegaConf  # noqa: E402

from odg.cli import user_errors  # noqa: E402
from odg.training.train import TrainConfig, plot_curve, train  # noqa: E402


@hydra.main(version_base="1.3", config_path=str(ROOT / "conf"), config_name="train")
def main(cfg: DictConfig) -> None:
    with user_errors():
        c = TrainConfig(**{k: v for k, v in OmegaConf.to_container(cfg, resolve=True).items() if k != "hydra"})
        if not Path(c.dataset).exists():
            from odg.errors import OdgError
            raise OdgError(f"dataset {c.dataset} not found; make it first: python runners/make_dataset.py --out {c.dataset}")
        summary = train(c)
        curve = Path(c.out_dir) / "curve.csv"
        fig = Path(c.export).with_suffix(".curve.png")
        plot_curve(curve, fig)
        print(f"[train] step {summary['step']} ({'finished' if summary['finished'] else 'paused'}), "
              f"exported {c.export}, curve {fig}")


if __name__ == "__main__":
    main()
