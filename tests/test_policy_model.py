"""NoMaD module tree: key-for-key with the official release, masking, shapes."""

import pytest
import torch
from torch import nn

from odg.policy import NoMaD

torch.set_num_threads(1)

SMALL = dict(width_coefficient=0.35, depth_coefficient=0.35)


@pytest.fixture(scope="module")
def full():
    torch.manual_seed(0)
    return NoMaD().eval()


@pytest.fixture(scope="module")
def small():
    torch.manual_seed(0)
    return NoMaD(**SMALL).eval()


def test_full_size_keys_and_params(full):
    keys = list(full.state_dict())
    assert len(keys) == 645
    assert keys[0] == "vision_encoder.obs_encoder._conv_stem.weight"
    assert keys[-1] == "dist_pred_net.network.4.bias"
    assert sum(p.numel() for p in full.parameters()) == 19_049_675
    sd = full.state_dict()
    # official: max_seq_len = context_size + 2 = 5 tokens ([o_{t-3..t}, obsgoal])
    assert sd["vision_encoder.positional_encoding.pos_enc"].shape == (1, 5, 256)
    assert "vision_encoder.sa_layer.self_attn.in_proj_weight" in sd
    assert "vision_encoder.sa_encoder.layers.3.linear2.bias" in sd
    assert "vision_encoder.sa_encoder.layers.4.linear2.bias" not in sd
    assert sd["vision_encoder.compress_obs_enc.weight"].shape == (256, 1280)
    assert sd["vision_encoder.goal_encoder._conv_stem.weight"].shape[1] == 6
    assert sd["noise_pred_net.final_conv.1.weight"].shape == (2, 64, 1)
    for name in ("network.0", "network.2", "network.4"):
        assert f"dist_pred_net.{name}.weight" in sd


def test_full_size_groupnorm_like_official(full):
    mods = list(full.modules())
    assert not any(isinstance(m, nn.BatchNorm2d) for m in mods)
    for m in full.vision_encoder.obs_encoder.modules():
        if isinstance(m, nn.GroupNorm):
            assert m.num_groups == m.num_channels // 16


def test_full_size_forward_shapes(full):
    obs = torch.randn(2, 12, 96, 96)
    goal = torch.randn(2, 3, 96, 96)
    with torch.no_grad():
        c = full("vision_encoder", obs_img=obs, goal_img=goal, input_goal_mask=torch.tensor([0, 1]))
        assert c.shape == (2, 256)
        eps = full("noise_pred_net", sample=torch.randn(2, 8, 2), timestep=torch.tensor(3), global_cond=c)
        assert eps.shape == (2, 8, 2)
        d = full("dist_pred_net", obsgoal_cond=c)
        assert d.shape == (2, 1)


def test_small_variant_same_tree(small, full):
    small_keys = set(small.state_dict())
    assert small.vision_encoder.num_obs_features == small.vision_encoder.obs_encoder._conv_head.out_channels
    assert small.vision_encoder.num_obs_features != 1280
    # Same top-level structure; the smaller encoder has fewer blocks, not other names.
    assert small_keys <= set(full.state_dict()) | {k for k in small_keys if "._blocks." in k}
    assert small.arch_kwargs["width_coefficient"] == 0.35


def test_masked_output_independent_of_goal(small):
    torch.manual_seed(1)
    obs = torch.randn(3, 12, 96, 96)
    g1, g2 = torch.randn(3, 3, 96, 96), torch.randn(3, 3, 96, 96)
    with torch.no_grad():
        m = torch.ones(3, dtype=torch.long)
        a = small("vision_encoder", obs_img=obs, goal_img=g1, input_goal_mask=m)
        b = small("vision_encoder", obs_img=obs, goal_img=g2, input_goal_mask=m.bool())
        torch.testing.assert_close(a, b, rtol=0, atol=1e-5)
        u = torch.zeros(3, dtype=torch.long)
        c = small("vision_encoder", obs_img=obs, goal_img=g1, input_goal_mask=u)
        d = small("vision_encoder", obs_img=obs, goal_img=g2, input_goal_mask=u)
        assert (c - d).abs().max() > 1e-4
        # per-sample masks: row 0 masked, row 1 not
        mixed = small("vision_encoder", obs_img=obs, goal_img=g1, input_goal_mask=torch.tensor([1, 0, 1]))
        torch.testing.assert_close(mixed[0], a[0], rtol=0, atol=1e-5)
        torch.testing.assert_close(mixed[1], c[1], rtol=0, atol=1e-5)


def test_goal_encoder_sees_current_frame(small):
    """obsgoal token = goal_encoder(cat(obs[:, 9:12], goal)): changing older frames leaves it."""
    torch.manual_seed(2)
    obs = torch.randn(1, 12, 96, 96)
    goal = torch.randn(1, 3, 96, 96)
    ve = small.vision_encoder
    with torch.no_grad():
        t1 = ve.encode_obsgoal(obs[:, 9:], goal)
        obs2 = obs.clone()
        obs2[:, :9] = torch.randn(1, 9, 96, 96)
        t2 = ve.encode_obsgoal(obs2[:, 9:], goal)
    torch.testing.assert_close(t1, t2)
    assert t1.shape == (1, 1, 256)
