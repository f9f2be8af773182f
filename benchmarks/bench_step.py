"""Control-cycle latency against a faithful replica of NoMaD's official exploration step.

    python benchmarks/bench_step.py [--repeats 30] [--threads 1] [--checkpoint PATH] [--profile]
                                    [--json PATH | --update-tracked]

The replica follows visualnav-transformer ``deployment/src/explore.py``: every cycle it
re-encodes all 4 context frames and a (random) goal image through ``vision_encoder`` with the goal
masked, repeats the context for 8 samples and runs 10 DDPM steps, all eager PyTorch. Our cycle
(``PolicyRunner``) encodes only the newest frame (the tokens of the previous 3 are kept), skips
the goal encoder when the goal is masked, runs the networks through an inference engine
(``policy.engine``: eager | exact | fast), adds the direction-cost gradient (Eq. 5/6) in the last
3 steps and computes the onboard BEV + heading selection (Eq. 7) and the PD command. Both run on
the same model and inputs, side by side; the benchmark asserts that for the same noise they give
the same trajectories (``eager``/``exact``: bit for bit against our eager path, ``fast``: to float
rounding: relative 1e-5, plus 1e-4 absolute when guided; all within a relative 1e-5 of the
official replica, whose own batched encoder differs from per-frame encoding at that level). Medians over ``--repeats`` rounds; ratios are medians of per-round ratios. The
simulator's own stages (onboard render, physics) are timed on the noobs office for completeness.

First line: the CPU, ATen's dispatch capability and the instruction-set flags that decide the
float kernels (the figures differ by CPU). The headline is the shipped checkpoint's ratio, the
one users run, beside the full-size model's. Last line, for scripts:
``ratio cycle/official=<x> guidance_overhead=<y> sim_ratio=<z>`` (default engine; x, y: full-size
model, z: the shipped checkpoint). Every printed figure also goes to ``--json`` (``benchmarks/_results.py``):
``figures.simulator`` (render, physics), ``figures.models.{full,sim}`` (official step, BEV +
selection, PD, the guidance hook's own time, and per engine: encode, sampling, cycle, ratio,
guidance overhead (guided over unguided sampling, less one) and the hook's own time over the
unguided sampling (the same cost measured directly, steadier on a noisy machine), max |diff|) and
``figures.summary`` (the last two lines).
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _results import add_json_argument, check_writable, cpu_isa, write_results  # noqa: E402
from odg.eval.provenance import cpu_model  # noqa: E402

from odg.config import CONF_DIR, policy_checkpoint  # noqa: E402
from odg.control.pd import pd_control  # noqa: E402
from odg.guidance.base import GuidanceTarget  # noqa: E402
from odg.guidance.direction import DirectionGuidance  # noqa: E402
from odg.guidance.goal import GoalGuidance  # noqa: E402
from odg.mapping.bev import traversability_bev  # noqa: E402
from odg.policy.actions import to_positions  # noqa: E402
from odg.policy.checkpoint import load_nomad  # noqa: E402
from odg.policy.engine import ENGINES  # noqa: E402
from odg.policy.nomad import build_nomad  # noqa: E402
from odg.policy.preprocess import transform_frames  # noqa: E402
from odg.policy.runtime import PolicyRunner  # noqa: E402
from odg.selection.traversability import TraversabilitySelector  # noqa: E402

DEFAULT_ENGINE = "fast"


@torch.no_grad()
def official_explore_step(model, sampler, context_frames, generator, num_samples=8):
    """NoMaD explore.py, one cycle (random fake goal, goal masked, 10 DDPM steps)."""
    obs_images = transform_frames(context_frames)
    fake_goal = torch.randn((1, 3, 96, 96))
    mask = torch.ones(1).long()
    obs_cond = model("vision_encoder", obs_img=obs_images, goal_img=fake_goal, input_goal_mask=mask)
    obs_cond = obs_cond.repeat(num_samples, 1)
    naction = torch.randn((num_samples, 8, 2), generator=generator)
    sched = sampler.scheduler
    sched.set_timesteps(10)
    for k in sched.timesteps[:]:
        noise_pred = model("noise_pred_net", sample=naction, timestep=k, global_cond=obs_cond)
        naction = sched.step(model_output=noise_pred, timestep=k, sample=naction, generator=generator).prev_sample
    return to_positions(naction)


def _interleaved(fns: dict, repeats: int) -> dict:
    """Median ms of each callable, run round-robin (one call of each per round, in a fresh
    random order each round) so that a machine that slows down mid-run slows every entry alike,
    no entry always follows the same neighbour (cache and allocator state), and the ratios stay
    fair. An entry
    may be ``(setup, fn)``: ``setup`` runs untimed right before ``fn`` (to give every sampling
    variant the same cache state: just after a frame was encoded, as in the real cycle)."""
    fns = {k: v if isinstance(v, tuple) else (None, v) for k, v in fns.items()}
    for setup, fn in fns.values():  # warm-up (first traced call, allocator)
        if setup:
            setup()
        fn()
    ts = {k: [] for k in fns}
    order = np.random.default_rng(0)
    names = list(fns)
    for _ in range(repeats):
        for k in order.permutation(names):
            setup, fn = fns[k]
            if setup:
                setup()
            t = time.perf_counter()
            fn()
            ts[k].append(time.perf_counter() - t)
    out = {k: float(np.median(v) * 1e3) for k, v in ts.items()}
    out["_raw"] = {k: np.asarray(v) for k, v in ts.items()}
    return out


class _Scene:
    """The noobs office with the robot at path 1's start: real frames for render/BEV/physics."""

    def __init__(self):
        from hydra import compose, initialize_config_dir

        from odg.config import CONF_DIR
        from odg.factory import build_parts
        from odg.sim.world import World

        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name="config", overrides=["env=noobs"])
        parts = build_parts(cfg)
        self.robot = parts.robot
        self.world = World(parts.layout, robot=parts.robot, onboard=parts.camera)
        s = parts.layout.path(1).start
        self.world.spawn_robot(s[0], s[1], np.radians(s[2]))
        self.frame = self.world.onboard_frame()
        self.selector = TraversabilitySelector()
        from odg.mapping.map_localization import MapLocalizer, edge_field
        from odg.sim.groundtruth import scene_grid

        # localizer=map's match at its most points: 300 of M's edge cells within 4 m, as a scan
        # from 0.1 m and 1 deg off the pose (the frame's own points above 0.85 m are fewer here)
        self.pose = np.array([s[0], s[1], np.radians(s[2])])
        grid = scene_grid(parts.layout)
        self.localizer = MapLocalizer()
        self.localizer.reset(self.pose, grid)
        rows, cols = np.nonzero(edge_field(grid, self.localizer.sigma_m) == 1.0)
        xy = grid.cell_to_world(rows, cols) - self.pose[:2]
        xy = xy[np.hypot(*xy.T) < 4.0][:: max(1, int(np.hypot(*xy.T).size // 300))][:300]
        self.scan = xy  # body frame at yaw 0
        self.odom = self.pose + np.array([0.1, -0.05, np.radians(1.0)])

    def localize(self):
        return self.localizer.correct_scan(self.scan, self.odom, 0.0)

    def bev_select(self, d_hat):
        f = self.frame.depth
        grid = traversability_bev(f.depth, f.intrinsics, f.calibration, robot_radius=self.robot.radius)
        return self.selector.select(grid, d_hat).direction


def bench(model, label, repeats, frames, scene, engines):
    target = GuidanceTarget(direction=np.array([0.6, 0.8]), waypoint=np.array([1.0, 1.0]), metres_per_unit=0.0775)
    dg, gg = DirectionGuidance(), GoalGuidance()
    ref = PolicyRunner(model, engine="eager")
    for f in frames[:4]:
        ref.observe(f)
    off = official_explore_step(model, ref.sampler, frames[:4], torch.Generator().manual_seed(7))
    ref_pos = ref.act(torch.Generator().manual_seed(7)).result.positions
    ref_dir = ref.act(torch.Generator().manual_seed(7), dg.bind(target), dg.guide_steps).result.positions
    g = torch.Generator().manual_seed(0)
    fns = {"official_step": lambda: official_explore_step(model, ref.sampler, frames[:4], g)}
    diffs = {}
    for name in engines:
        runner = PolicyRunner(model, engine=name)
        for f in frames[:4]:
            runner.observe(f)
        ours = runner.act(torch.Generator().manual_seed(7)).result.positions
        ours_dir = runner.act(torch.Generator().manual_seed(7), dg.bind(target), dg.guide_steps).result.positions
        diffs[name] = float((off - ours).abs().max())
        assert torch.allclose(off, ours, atol=1e-5, rtol=1e-5), (name, diffs[name])
        if name in ("eager", "exact"):
            assert torch.equal(ours, ref_pos) and torch.equal(ours_dir, ref_dir), name
        else:  # the cosine cost's curvature (1/|delta|) amplifies rounding a little: 1e-4 units
            assert torch.allclose(ours_dir, ref_dir, atol=1e-4, rtol=1e-5), (name, float((ours_dir - ref_dir).abs().max()))

        def cycle(runner=runner, i=[4]):
            runner.observe(frames[i[0] % len(frames)])
            i[0] += 1
            scene.bev_select(target.direction)
            out = runner.act(g, dg.bind(target), dg.guide_steps)
            pd_control(out.positions_m[0, 2], dt=0.25, max_v=0.31, max_w=1.9)

        def enc(runner=runner):
            runner.observe(frames[1])

        fns.update({
            f"{name}/encode": lambda runner=runner: runner.observe(frames[0]),
            f"{name}/sample_unguided": (enc, lambda runner=runner: runner.act(g)),
            f"{name}/sample_direction": (enc, lambda runner=runner: runner.act(g, dg.bind(target), dg.guide_steps)),
            f"{name}/sample_goal": (enc, lambda runner=runner: runner.act(g, gg.bind(target), gg.guide_steps)),
            f"{name}/cycle": cycle,
        })
    a_k = torch.rand(8, 8, 2, generator=torch.Generator().manual_seed(3)) * 2 - 1

    def hook(guidance):  # the sampler's guided iterations, without the network: the hook's own cost
        bound = guidance.bind(target)
        for _ in range(guidance.guide_steps):
            with torch.inference_mode(False):
                bound.apply(a_k.clone())

    fns["hook_direction"] = lambda: hook(dg)
    fns["hook_goal"] = lambda: hook(gg)
    fns["bev_select"] = lambda: scene.bev_select(target.direction)
    fns["pd"] = lambda: pd_control(np.array([0.5, 0.1]), dt=0.25, max_v=0.31, max_w=1.9)
    t = _interleaved(fns, repeats)
    res = {"official_step": t["official_step"], "bev_select": t["bev_select"], "pd": t["pd"],
           "hook_direction": t["hook_direction"], "hook_goal": t["hook_goal"]}
    print(f"\n[{label}]  official explore.py step (replica): {res['official_step']:.2f} ms; "
          f"BEV + selection {t['bev_select']:.2f} ms, PD {t['pd'] * 1e3:.1f} us; the guidance hook itself "
          f"({dg.guide_steps} steps): direction {t['hook_direction']:.2f} ms, goal {t['hook_goal']:.2f} ms")
    print(f"  {'engine':8s} {'encode':>8s} {'unguided':>9s} {'direction':>9s} {'goal':>8s} "
          f"{'cycle':>8s} {'ratio':>6s} {'guid.ovh':>8s} {'hook':>6s}  max|diff| vs official")
    for name in engines:
        r = {k.split("/", 1)[1]: v for k, v in t.items() if k.startswith(name + "/")}
        r["bev_select"], r["pd"], r["max_diff"] = t["bev_select"], t["pd"], diffs[name]
        raw = t["_raw"]
        # per-round ratios (same round = same machine state), then the median over rounds
        r["ratio"] = float(np.median(raw[f"{name}/cycle"] / raw["official_step"]))
        r["guidance_overhead"] = max(
            float(np.median(raw[f"{name}/sample_{g}"] / raw[f"{name}/sample_unguided"])) - 1.0 for g in ("direction", "goal"))
        # the hook's own time over the unguided sampling: the same overhead measured directly, not
        # as the difference of two medians tens of times larger than it (which a noisy machine swamps)
        r["hook_fraction"] = max(t["hook_direction"], t["hook_goal"]) / r["sample_unguided"]
        res[name] = r
        print(f"  {name:8s} {r['encode']:8.2f} {r['sample_unguided']:9.2f} {r['sample_direction']:9.2f} "
              f"{r['sample_goal']:8.2f} {r['cycle']:8.2f} {r['ratio']:6.3f} {r['guidance_overhead']:8.3f} "
              f"{r['hook_fraction']:6.3f}  {diffs[name]:.1e}")
    return res


def _profile(model, frames):
    """torch.profiler table of 20 default-engine cycles (self CPU time, top ops)."""
    from torch.profiler import profile

    runner = PolicyRunner(model, engine=DEFAULT_ENGINE)
    for f in frames[:4]:
        runner.observe(f)
    g = torch.Generator().manual_seed(0)
    target = GuidanceTarget(direction=np.array([0.6, 0.8]), waypoint=np.array([1.0, 1.0]), metres_per_unit=0.0775)
    dg = DirectionGuidance()
    for _ in range(3):
        runner.observe(frames[0])
        runner.act(g, dg.bind(target), dg.guide_steps)
    with profile() as p:
        for i in range(20):
            runner.observe(frames[i % len(frames)])
            runner.act(g, dg.bind(target), dg.guide_steps)
    print("\n[torch.profiler, 20 cycles, default engine, full-size model]")
    print(p.key_averages().table(sort_by="self_cpu_time_total", row_limit=12))


def _model_figures(res, label, model, engines) -> dict:
    """One model's printed figures (``bench``'s result), units in the key names."""
    out = {
        "label": label,
        "params": int(sum(p.numel() for p in model.parameters())),
        "official_step_ms": res["official_step"],
        "bev_select_ms": res["bev_select"],
        "pd_us": res["pd"] * 1e3,
        "guidance_hook_ms": {"direction": res["hook_direction"], "goal": res["hook_goal"]},
        "engines": {},
    }
    for name in engines:
        r = res[name]
        out["engines"][name] = {
            "encode_ms": r["encode"],
            "sample_unguided_ms": r["sample_unguided"],
            "sample_direction_ms": r["sample_direction"],
            "sample_goal_ms": r["sample_goal"],
            "cycle_ms": r["cycle"],
            "ratio_cycle_over_official": r["ratio"],
            "guidance_overhead_fraction": r["guidance_overhead"],
            "guidance_hook_fraction": r["hook_fraction"],
            "max_abs_diff_vs_official": r["max_diff"],
        }
    return out


def _available(engines) -> list[str]:
    import importlib.util

    runtime = {"onnx": "onnxruntime", "openvino": "openvino"}  # optional dependencies
    return [e for e in engines if e not in runtime or importlib.util.find_spec(runtime[e]) is not None]


def _realistic_sensors():
    """``sensors=realistic`` bound to an episode (conf/sensors/realistic.yaml)."""
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    return instantiate(OmegaConf.load(CONF_DIR / "sensors" / "realistic.yaml")).episode(0)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--checkpoint", default=str(policy_checkpoint()), help="default: policy=nomad_sim's")
    ap.add_argument("--engines", default=",".join(_available(ENGINES)), help="comma-separated subset of " + ",".join(ENGINES)
                    + " (default: those installed; onnx needs onnxruntime, openvino openvino)")
    ap.add_argument("--profile", action="store_true", help="also print a torch.profiler table")
    add_json_argument(ap, __file__)
    a = ap.parse_args(argv)
    check_writable(a.json)
    engines = [e for e in a.engines.split(",") if e]
    if DEFAULT_ENGINE not in engines:
        engines.append(DEFAULT_ENGINE)
    torch.set_num_threads(a.threads)
    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 255, (120, 160, 3), dtype=np.uint8) for _ in range(8)]
    isa = cpu_isa()
    print(f"CPU {cpu_model() or platform.processor() or '?'} (ATen {isa['aten_cpu_capability']}; "
          f"{' '.join(isa['isa_flags'] or []) or 'flags unknown'})")
    print(f"torch {torch.__version__}, {torch.get_num_threads()} thread(s), {a.repeats} repeats")
    scene = _Scene()
    try:
        sens, frame0 = _realistic_sensors(), scene.world.onboard_frame()
        sim_stage = _interleaved({"render": scene.world.onboard_frame,
                                  "physics": lambda: scene.world.step(0.2, 0.3, 0.25),
                                  "sensors": lambda: (sens.onboard_frame(frame0), sens.drive()),
                                  "localize": scene.localize}, a.repeats)
        print(f"simulator: onboard render {sim_stage['render']:.2f} ms, physics step (0.25 s) {sim_stage['physics']:.2f} ms; "
              f"sensors=realistic per cycle (stereo depth model + drive error) {sim_stage['sensors']:.2f} ms")
        torch.manual_seed(0)  # the random weights of the full-size model
        full_model = build_nomad().eval()
        labels = {"full": "full-size NoMaD (random weights)", "sim": "shipped sim checkpoint"}
        full = bench(full_model, labels["full"], a.repeats, frames, scene, engines)
        sim_model = load_nomad(a.checkpoint)
        sim = bench(sim_model, labels["sim"], a.repeats, frames, scene, engines)
        if a.profile:
            _profile(full_model, frames)
    finally:
        scene.world.close()
    d, s = full[DEFAULT_ENGINE], sim[DEFAULT_ENGINE]
    print(f"\nheadline, the shipped checkpoint (what users run), {DEFAULT_ENGINE} engine: "
          f"cycle/official = {s['ratio']:.3f} (guidance overhead {s['guidance_overhead']:.3f}); "
          f"full-size random weights: {d['ratio']:.3f}")
    best = min(engines, key=lambda e: sim[e]["ratio"])
    print(f"fastest engine here, the shipped checkpoint: {best}, cycle/official = {sim[best]['ratio']:.3f} "
          f"(full-size: {full[best]['ratio']:.3f}; target <= 0.25); the guidance hook "
          f"{sim[best]['hook_fraction']:.3f} of its unguided sampling (full-size {full[best]['hook_fraction']:.3f}; "
          f"target <= 0.05)")
    print(f"sensors=realistic: {sim_stage['sensors']:.2f} ms per cycle = {sim_stage['sensors'] / s['cycle']:.3f} "
          f"of the shipped checkpoint's {DEFAULT_ENGINE} cycle (target <= 0.05)")
    print(f"localizer=map: {sim_stage['localize']:.2f} ms per match, every 4th cycle: {sim_stage['localize'] / 4 / s['cycle']:.3f} "
          f"of the cycle")
    print(f"ratio cycle/official={d['ratio']:.3f} guidance_overhead={d['guidance_overhead']:.3f} "
          f"sim_ratio={s['ratio']:.3f}")
    write_results(a.json, __file__, {
        "torch_version": torch.__version__,
        "threads": torch.get_num_threads(),
        "repeats": a.repeats,
        "engines_run": engines,
        "default_engine": DEFAULT_ENGINE,
        "simulator": {"render_ms": sim_stage["render"], "physics_ms": sim_stage["physics"],
                      "sensors_realistic_ms": sim_stage["sensors"],
                      "localize_match_ms": sim_stage["localize"],
                      "physics_simulated_s": 0.25},
        "models": {"full": _model_figures(full, labels["full"], full_model, engines),
                   "sim": _model_figures(sim, labels["sim"], sim_model, engines)},
        "summary": {  # the last two printed lines
            "ratio_cycle_over_official": d["ratio"],
            "guidance_overhead_fraction": d["guidance_overhead"],
            "sim_ratio_cycle_over_official": sim[DEFAULT_ENGINE]["ratio"],
            "fastest_engine": best,
            "fastest_engine_sim_ratio": sim[best]["ratio"],
            "fastest_engine_full_ratio": full[best]["ratio"],
        },
    }, args=a, argv=argv)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
