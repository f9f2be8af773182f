"""Shared fixtures: a tiny layout kept outside the repo and a tiny checkpoint of the NoMaD tree."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("WANDB_MODE", "disabled")

TINY_ENV = """\
name: tiny
room: {size: [3.0, 2.4], wall_height: 1.5}
furniture:
  - {kind: box, center: [1.5, 0.5], size: [0.4, 0.4], height: 0.5}
post_map_obstacles:
  fixed: []
  random: {count: 1, seed: 0, min_clearance_to_start_goal: 0.5}
paths:
  - {start: [0.5, 1.4, 0], goal: [2.5, 1.4]}
  - {start: [0.5, 0.5, 90], goal: [2.5, 0.6]}
"""


@pytest.fixture(scope="session")
def tiny_conf_dir(tmp_path_factory) -> Path:
    """A user config dir (for hydra.searchpath) holding env/tiny.yaml."""
    d = tmp_path_factory.mktemp("userconf")
    (d / "env").mkdir()
    (d / "env" / "tiny.yaml").write_text(TINY_ENV)
    return d


@pytest.fixture(scope="session")
def tiny_checkpoint(tmp_path_factory) -> Path:
    """A small random-weight checkpoint in the official format (+ sidecar)."""
    import torch

    from odg.policy.checkpoint import save_nomad
    from odg.policy.nomad import build_nomad

    torch.manual_seed(0)
    model = build_nomad(width_coefficient=0.1, depth_coefficient=0.1, mha_num_attention_layers=1)
    path = tmp_path_factory.mktemp("ckpt") / "tiny.pth"
    save_nomad(model, path, metadata={"note": "test"}, half=True)
    return path


def load_runner(name: str):
    """Import ``runners/<name>.py`` as a module (the runners are scripts, not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"runner_{name}", ROOT / "runners" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_cli(args: list[str], cwd: Path = ROOT, timeout: float = 300):
    import subprocess

    env = dict(os.environ, WANDB_MODE="disabled", HYDRA_FULL_ERROR="0")
    env.pop("ODG_DEBUG", None)
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
