"""Checkpoints: official-format round trip, wrappers, fp16 sidecar, bad files, inspect CLI."""

import json

import pytest
import torch

from odg.errors import CheckpointError
from odg.policy import NoMaD, load_nomad, save_nomad
from odg.policy.checkpoint import load_state_dict_file, sidecar_path
from odg.policy.inspect import main as inspect_main

torch.set_num_threads(1)

SMALL = dict(width_coefficient=0.35, depth_coefficient=0.35, down_dims=(32, 64, 128))


@pytest.fixture(scope="module")
def small():
    torch.manual_seed(0)
    return NoMaD(**SMALL).eval()


def _outputs(m):
    torch.manual_seed(11)
    obs, goal = torch.randn(2, 12, 96, 96), torch.randn(2, 3, 96, 96)
    with torch.no_grad():
        c = m("vision_encoder", obs_img=obs, goal_img=goal, input_goal_mask=torch.tensor([0, 1]))
        e = m("noise_pred_net", sample=torch.ones(2, 8, 2), timestep=torch.tensor(5), global_cond=c)
    return c, e


def _same_weights(a, b, **kw):
    sa, sb = a.state_dict(), b.state_dict()
    assert list(sa) == list(sb)
    for k in sa:
        torch.testing.assert_close(sb[k], sa[k], **kw)


def test_round_trip_official_format(small, tmp_path):
    p = tmp_path / "nomad_small.pth"
    save_nomad(small, p, metadata={"action_stats": {"min": [-2.5, -4], "max": [5, 4]}, "data_seed": 3})
    raw = torch.load(p, weights_only=True)
    assert isinstance(raw, dict) and list(raw) == list(small.state_dict())  # plain state dict
    meta = json.loads(sidecar_path(p).read_text())
    assert meta["arch"]["width_coefficient"] == 0.35 and meta["data_seed"] == 3
    m = load_nomad(p)
    assert not m.training
    _same_weights(small, m, rtol=0, atol=0)
    for x, y in zip(_outputs(small), _outputs(m)):
        torch.testing.assert_close(x, y)


def test_module_prefix_and_wrappers(small, tmp_path):
    sd = small.state_dict()
    for i, obj in enumerate([{f"module.{k}": v for k, v in sd.items()}, {"model": sd},
                             {"state_dict": {f"module.{k}": v for k, v in sd.items()}, "epoch": 3}]):
        p = tmp_path / f"w{i}.pth"
        torch.save(obj, p)
        assert list(load_state_dict_file(p)) == list(sd)
        m = load_nomad(p, **SMALL)  # no sidecar: arch from overrides
        _same_weights(small, m, rtol=0, atol=0)


def test_fp16_storage(small, tmp_path):
    p = tmp_path / "half.pth"
    save_nomad(small, p, half=True)
    raw = torch.load(p, weights_only=True)
    assert raw["vision_encoder.compress_obs_enc.weight"].dtype == torch.float16
    assert json.loads(sidecar_path(p).read_text())["dtype"] == "float16"
    m = load_nomad(p)
    assert all(t.dtype == torch.float32 for t in m.state_dict().values() if t.is_floating_point())
    _same_weights(small, m, rtol=1e-3, atol=1e-3)


def test_missing_file(tmp_path):
    with pytest.raises(CheckpointError, match="not found") as e:
        load_nomad(tmp_path / "nope.pth")
    assert "\n" not in str(e.value)


def test_truncated_file(small, tmp_path):
    p = tmp_path / "trunc.pth"
    save_nomad(small, p)
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 3])
    with pytest.raises(CheckpointError, match="corrupt or truncated") as e:
        load_nomad(p)
    assert "\n" not in str(e.value)
    p.write_bytes(b"not a checkpoint at all")
    with pytest.raises(CheckpointError, match="corrupt"):
        load_state_dict_file(p)


def test_other_architecture_lists_keys(small, tmp_path):
    p = tmp_path / "other.pth"
    save_nomad(small, p)
    sidecar_path(p).unlink()  # -> full-size official architecture
    with pytest.raises(CheckpointError) as e:
        load_nomad(p)
    msg = str(e.value)
    assert "\n" not in msg
    assert "missing (vision_encoder.obs_encoder._blocks." in msg
    assert "mis-shaped (vision_encoder.obs_encoder._conv_stem.weight: ckpt (16, 3, 3, 3) vs model (32, 3, 3, 3)" in msg
    assert "0 unexpected" in msg
    # a renamed key is reported as unexpected
    sd = small.state_dict()
    sd["extra.weight"] = torch.zeros(1)
    torch.save(sd, p)
    with pytest.raises(CheckpointError, match=r"1 unexpected \(extra.weight\)"):
        load_nomad(p, **SMALL)


def test_inspect_cli(small, tmp_path, capsys):
    p = tmp_path / "ok.pth"
    save_nomad(small, p)
    assert inspect_main([str(p)]) == 0
    n = sum(x.numel() for x in small.parameters())
    assert f"{n:,} parameters" in capsys.readouterr().out
    assert inspect_main([str(p), "--arch", "full"]) == 1
    out = capsys.readouterr().out
    assert "missing keys" in out and "mis-shaped keys" in out
    assert inspect_main([str(tmp_path / "nope.pth")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error:") and err.count("\n") == 1
