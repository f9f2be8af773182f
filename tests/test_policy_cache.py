"""One model + engine per process (issue 5 soak): episodes of a sweep worker reuse them, so
neither tracing time nor TorchScript's per-trace memory accumulates."""

from __future__ import annotations

from hydra import compose, initialize_config_dir

from odg import factory
from odg.config import CONF_DIR
from odg.factory import load_policy
from odg.sim.world import RobotSpec


def _cfg(*overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def test_episodes_share_one_engine_and_the_cache_holds_one(tiny_checkpoint):
    cfg = _cfg(f"policy.checkpoint={tiny_checkpoint}")
    a, b = load_policy(cfg, RobotSpec(), 4.0), load_policy(cfg, RobotSpec(), 4.0)
    assert a is not b and a.engine is b.engine and a.model is b.model
    c = load_policy(_cfg(f"policy.checkpoint={tiny_checkpoint}", "policy.num_samples=3"), RobotSpec(), 4.0)
    assert c.engine is not a.engine and c.num_samples == 3
    assert len(factory._POLICY_CACHE) == 1
    d = load_policy(_cfg(f"policy.checkpoint={tiny_checkpoint}", "policy.engine=exact"), RobotSpec(), 4.0)
    assert d.engine.noise_net is not c.engine.noise_net and len(factory._POLICY_CACHE) == 1
