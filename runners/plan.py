"""Map and plan one environment without running an episode: overhead map, paths, RDP segments.

    python runners/plan.py env=noobs
    python runners/plan.py env=randobs hydra.run.dir=/tmp/plan_randobs
    python runners/plan.py env=noobs planner.inflation_radius=0.6 segmenter.epsilon=0.1

It builds the PyBullet world of the layout, captures every overhead camera once and maps it with
``mapper.overhead`` (:func:`odg.eval.episode.build_map`), plans every path of the layout with
``planner`` and segments it with ``segmenter`` (the same config groups as ``run.py``), prints one
line per path and writes into the run dir:

    map.npz        the occupancy grid (OccupancyGrid.save_npz: grid, origin_xy, resolution)
    map.png        overhead depth (colourised, colourbar in m) beside the grid (paper Fig. 3)
    paths.json     one entry per path: path, start, goal, dense_path [[x, y], ...] (m),
                   breakpoints (indices into dense_path), headings_deg, length_m
    segments.png   dense paths, RDP segments, breakpoints and headings θ_k over the grid (Fig. 4)

The run dir defaults to ``outputs/plan/<env>/<date>_<time>``; pass ``hydra.run.dir=DIR`` to
choose it. Post-map obstacles are not part of the map (they are added after mapping in an
episode), so ``env=randobs`` plans on the same map as ``env=noobs``.

A layout of your own, kept outside the repo: write ``/abs/dir/env/<myname>.yaml`` (the schema of
``conf/env/noobs.yaml``; see ``odg/sim/layout.py``) and add that dir to Hydra's search path:

    python runners/plan.py 'hydra.searchpath=[file:///abs/dir]' env=<myname>

Bad input (an unknown env, a malformed layout, a start or goal inside an obstacle or outside the
map, an unreachable goal) exits with status 2 and one ``error: ...`` line on stderr; set
``ODG_DEBUG=1`` for the traceback.
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import hydra  # noqa: E402
from hydra.core.hydra_config import HydraConfig  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

import odg.config  # noqa: E402,F401  (registers resolvers)
from odg.cli import ensure_writable_dir, guard_cli, user_errors  # noqa: E402
from odg.factory import instantiate_part  # noqa: E402
from odg.sim.layout import layout_from_cfg  # noqa: E402
from odg.errors import PlanningError  # noqa: E402

CONF_DIR = ROOT / "conf"
DEFAULT_RUN_DIR = "outputs/plan/${env.name}/${now:%Y-%m-%d_%H-%M-%S}"


def path_entry(k: int, spec, seg, length_m: float) -> dict:
    return {
        "path": k,
        "start": [float(v) for v in spec.start],
        "goal": [float(v) for v in spec.goal],
        "dense_path": [[float(x), float(y)] for x, y in seg.points],
        "breakpoints": [int(b) for b in seg.breakpoints],
        "headings_deg": [float(math.degrees(t)) for t in seg.headings],
        "length_m": float(length_m),
    }


def plan_env(cfg: DictConfig, out_dir: Path) -> list[dict]:
    layout = layout_from_cfg(cfg.env)
    from odg.eval.episode import build_map
    from odg.planning.report import map_figure, segments_figure
    from odg.sim.world import World

    mapper = instantiate_part(cfg.mapper.overhead, "mapper.overhead")
    planner = instantiate_part(cfg.planner, "planner")
    segmenter = instantiate_part(cfg.segmenter, "segmenter")
    robot = instantiate_part(cfg.robot, "robot")
    camera = instantiate_part(cfg.camera, "camera")
    ensure_writable_dir(out_dir)

    with World(layout, robot=robot, onboard=camera) as world:
        frames, grid = build_map(world, mapper)
    grid.save_npz(out_dir / "map.npz")
    fig = map_figure([f.depth for f in frames], grid, title=f"{layout.name}: overhead depth and occupancy grid")
    fig.savefig(out_dir / "map.png")

    entries, segs = [], []
    for k, spec in enumerate(layout.paths, start=1):
        try:
            planned = planner(grid, spec.start[:2], spec.goal)
        except PlanningError as e:
            raise PlanningError(f"{layout.source}: path {k}: {e}") from None
        seg = segmenter(planned.points)
        segs.append(seg)
        entries.append(path_entry(k, spec, seg, planned.length_m))
        heads = ", ".join(f"{h:.1f}" for h in entries[-1]["headings_deg"])
        print(f"path {k}: length {planned.length_m:.2f} m, {seg.num_segments} segments, headings [{heads}] deg",
              flush=True)
    (out_dir / "paths.json").write_text(json.dumps(entries, indent=1))
    fig = segments_figure(grid, segs, labels=[f"path {k}" for k in range(1, len(segs) + 1)],
                          title=f"{layout.name}: planned paths and RDP segments")
    fig.savefig(out_dir / "segments.png")
    return entries


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def main(cfg: DictConfig) -> None:
    with user_errors():
        plan_env(cfg, Path(HydraConfig.get().runtime.output_dir))


def _argv_with_default_run_dir(argv: list[str]) -> list[str]:
    if any(re.match(r"^\+{0,2}hydra\.run\.dir=", a) for a in argv[1:]):
        return argv
    return argv + [f"hydra.run.dir={DEFAULT_RUN_DIR}"]


if __name__ == "__main__":
    sys.argv = _argv_with_default_run_dir(sys.argv)
    guard_cli(CONF_DIR)
    main()
