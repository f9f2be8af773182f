"""NoMaD policy: model (key-for-key with the official release), checkpoints, DDPM sampler."""

from odg.policy.checkpoint import load_nomad, save_nomad
from odg.policy.nomad import NoMaD

__all__ = ["NoMaD", "load_nomad", "save_nomad"]
