"""Inference engines (issue 5): ``exact`` is bit-identical to the eager modules, ``fast`` equal
to float rounding; both on the full-size NoMaD tree and a scaled-down one."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from odg.errors import OdgError
from odg.policy.engine import ENGINES, make_engine
from odg.policy.fast_unet import GemmUnet1D, _Conv, _Upsample
from odg.policy.nomad import build_nomad
from odg.policy.runtime import PolicyRunner


@pytest.fixture(scope="module")
def full_model():
    torch.manual_seed(0)
    return build_nomad().eval()


@pytest.fixture(scope="module")
def small_model():
    torch.manual_seed(1)
    return build_nomad(width_coefficient=0.1, depth_coefficient=0.1, mha_num_attention_layers=1).eval()


def _inputs(model, n=8, seed=0, distinct=False):
    g = torch.Generator().manual_seed(seed)
    d = model.vision_encoder.obs_encoding_size
    cond = torch.randn(n if distinct else 1, d, generator=g)
    return torch.randn(n, 8, 2, generator=g), cond.expand(n, -1).contiguous()


@pytest.mark.parametrize("which", ["full_model", "small_model"])
def test_exact_engine_is_bit_identical(which, request):
    model = request.getfixturevalue(which)
    eng = make_engine(model, "exact")
    with torch.no_grad():
        for k in (9, 4, 0):
            a, c = _inputs(model, seed=k)
            ref = model("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c)
            assert torch.equal(eng("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c), ref)
        x = torch.randn(1, 3, 96, 96, generator=torch.Generator().manual_seed(3))
        assert torch.equal(eng.encode_frame(x), model.vision_encoder.encode_obs_frames(x))
        ve = model.vision_encoder
        obs = torch.randn(1, ve.context_size + 1, ve.obs_encoding_size)
        goal, mask = torch.zeros(1, 1, ve.obs_encoding_size), torch.ones(1, dtype=torch.long)
        assert torch.equal(eng.fuse(obs, goal, mask), ve.fuse(obs, goal, mask))


@pytest.mark.parametrize("which", ["full_model", "small_model"])
@pytest.mark.parametrize("distinct", [False, True])
def test_fast_engine_equals_eager_to_rounding(which, distinct, request):
    model = request.getfixturevalue(which)
    eng = make_engine(model, "fast")
    with torch.no_grad():
        for k in (9, 3, 0):
            a, c = _inputs(model, seed=k, distinct=distinct)
            ref = model("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c)
            out = eng("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c)
            assert torch.allclose(out, ref, atol=1e-5, rtol=1e-5), float((out - ref).abs().max())
        x = torch.randn(1, 3, 96, 96, generator=torch.Generator().manual_seed(3))
        ref = model.vision_encoder.encode_obs_frames(x)
        assert torch.allclose(eng.encode_frame(x), ref, atol=1e-5, rtol=1e-5)


def test_fast_unet_untraced_shapes_and_grad_mode(small_model):
    """Other sample counts run the same GEMM code untraced; grad-enabled calls use the eager net."""
    unet = small_model.noise_pred_net
    fast = GemmUnet1D(unet, num_samples=8, horizon=8)
    a, c = _inputs(small_model, n=3, seed=5)
    with torch.no_grad():
        ref = unet(a, 2, global_cond=c)
        assert torch.allclose(fast(a, torch.tensor(2), c), ref, atol=1e-5, rtol=1e-5)
        assert torch.allclose(fast(a, 2, c[:1]), ref, atol=1e-5, rtol=1e-5)  # one shared row broadcasts
    out = fast(a.requires_grad_(True), torch.tensor(2), c)
    assert out.requires_grad


@pytest.mark.parametrize("length", [1, 2, 3, 4, 8])
@pytest.mark.parametrize("kernel", [1, 3, 5])
def test_gemm_conv_matches_conv1d(length, kernel):
    torch.manual_seed(length * 10 + kernel)
    conv = nn.Conv1d(6, 5, kernel, padding=kernel // 2)
    x = torch.randn(4, 6, length)
    with torch.no_grad():
        assert torch.allclose(_Conv(conv, length)(x), conv(x), atol=1e-6)
        down = nn.Conv1d(6, 6, 3, 2, 1)
        if length >= 2:
            assert torch.allclose(_Conv(down, length)(x[:, :6]), down(x[:, :6]), atol=1e-6)


@pytest.mark.parametrize("length", [1, 2, 4])
def test_gemm_upsample_matches_conv_transpose(length):
    torch.manual_seed(length)
    up = nn.ConvTranspose1d(6, 4, 4, 2, 1)
    x = torch.randn(3, 6, length)
    assert _Upsample.supports(up)
    with torch.no_grad():
        assert torch.allclose(_Upsample(up)(x), up(x), atol=1e-6)


def test_runner_engines_agree_and_exact_matches_eager(small_model):
    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 255, (120, 160, 3), dtype=np.uint8) for _ in range(5)]
    out = {}
    for name in ("eager", "exact", "fast"):
        r = PolicyRunner(small_model, engine=name)
        for f in frames:
            r.observe(f)
        out[name] = r.act(torch.Generator().manual_seed(2)).positions_m
    assert np.array_equal(out["exact"], out["eager"])
    assert np.allclose(out["fast"], out["eager"], atol=1e-6)


def test_the_config_schema_offers_every_engine():
    from odg.schema import rule_for

    assert rule_for("policy.engine").choices == ENGINES


def test_unknown_engine_is_a_one_line_error(small_model):
    with pytest.raises(OdgError, match="policy.engine='turbo': choose one of fast, exact, eager, onnx, openvino"):
        make_engine(small_model, "turbo")


@pytest.mark.slow
@pytest.mark.parametrize("engine, runtime", [("onnx", "onnxruntime"), ("openvino", "openvino")])
def test_runtime_engine_equals_the_fast_one_to_rounding(small_model, tmp_path, monkeypatch, engine, runtime):
    pytest.importorskip(runtime)
    if engine == "onnx":
        pytest.importorskip("onnxscript")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))  # the export cache: made here, then read back
    eng = make_engine(small_model, engine)
    again = make_engine(small_model, engine)
    # ONNX Runtime runs an exported graph, cached on disk; OpenVINO's graph is built from the weights
    assert len(list((tmp_path / "odg" / "onnx").glob("*.onnx"))) == (1 if engine == "onnx" else 0)
    fast = make_engine(small_model, "fast")
    with torch.no_grad():
        for k in (9, 3, 0):
            a, c = _inputs(small_model, seed=k)
            ref = small_model("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c)
            out = eng("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c)
            assert torch.allclose(out, ref, atol=1e-5, rtol=1e-5), float((out - ref).abs().max())
            assert torch.equal(again("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c), out)
            assert torch.allclose(out, fast("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c), atol=1e-5)


@pytest.mark.slow
def test_openvino_film_rows_do_not_depend_on_what_ran_before(small_model, tmp_path, monkeypatch):
    """The FiLM rows are computed once per context for a fixed set of timesteps, so a step's
    output is the same in a fresh engine and in one that served other contexts first (a sweep
    worker runs many episodes)."""
    pytest.importorskip("openvino")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    used, fresh = make_engine(small_model, "openvino"), make_engine(small_model, "openvino")
    a, c = _inputs(small_model, seed=1)
    b, d = _inputs(small_model, seed=2)
    with torch.no_grad():
        for k in range(9, -1, -1):
            used("noise_pred_net", sample=a, timestep=torch.tensor(k), global_cond=c)
        for k in (3, 7):
            assert torch.equal(used("noise_pred_net", sample=b, timestep=torch.tensor(k), global_cond=d),
                               fresh("noise_pred_net", sample=b, timestep=torch.tensor(k), global_cond=d))


def test_openvino_refuses_an_upsampling_it_cannot_build_in_one_line(small_model, monkeypatch):
    pytest.importorskip("openvino")
    from odg.policy import fast_unet

    monkeypatch.setattr(fast_unet._Upsample, "supports", staticmethod(lambda conv: False))
    with pytest.raises(OdgError, match="policy.engine=openvino: this U-Net's upsampling .* use policy.engine=fast"):
        make_engine(small_model, "openvino")


@pytest.mark.parametrize("scale, horizon, down_dims", [(False, 8, (16, 32, 64)), (True, 8, (16, 32, 64)),
                                                         (True, 16, (16, 32)), (False, 4, (16, 32, 64))])
def test_openvino_graph_equals_the_gemm_body(scale, horizon, down_dims):
    """The channels-last graph against the fast core's body, on FiLM with and without scale, on
    levels long enough for unfold only (16 steps, 2 levels), dense ones, and an upsampling from
    one step (4 steps, 3 levels)."""
    pytest.importorskip("openvino")
    from odg.policy.fast_unet import _Core
    from odg.policy.openvino_graph import body_model
    from odg.policy.openvino_unet import openvino_model
    from odg.policy.unet1d import ConditionalUnet1D

    torch.manual_seed(4)
    unet = ConditionalUnet1D(2, global_cond_dim=12, diffusion_step_embed_dim=8, down_dims=down_dims,
                             cond_predict_scale=scale).eval()
    core = _Core(unet, horizon).eval()
    x = torch.randn(5, horizon, 2)
    film = torch.randn(1, sum(core.film_sizes))
    with torch.no_grad():
        ref = core.body(x, film).numpy()
    req = openvino_model(body_model(core, 5, horizon)).create_infer_request()
    out = req.infer({"sample": x.numpy(), "film": film.numpy()})[0]
    assert out.shape == ref.shape
    assert np.allclose(out, ref, atol=1e-5, rtol=1e-5), float(np.abs(out - ref).max())
