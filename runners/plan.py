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
from omegaconf import DictConfig, OmegaConf  # noqa: E402

import odg.config  # noqa: E402,F401  (registers resolvers)
from odg.cli import debug_enabled, user_errors  # noqa: E402
from odg.errors import LayoutError, OdgError, PlanningError  # noqa: E402

CONF_DIR = ROOT / "conf"
DEFAULT_RUN_DIR = "outputs/plan/${env.name}/${now:%Y-%m-%d_%H-%M-%S}"


# ---------------------------------------------------------------------------------------------
# command line checks Hydra would otherwise answer with a multi-line report


def _searchpath_dirs(argv: list[str]) -> list[Path] | None:
    """Directories of ``hydra.searchpath=[...]`` overrides (None if one is not a plain dir)."""
    dirs: list[Path] = []
    for a in argv:
        m = re.match(r"^\+{0,2}hydra\.searchpath=(.*)$", a)
        if not m:
            continue
        body = m.group(1).strip().strip("[]")
        for item in filter(None, (s.strip().strip("'\"") for s in body.split(","))):
            if item.startswith("file://"):
                dirs.append(Path(item[len("file://"):]))
            elif "://" in item:
                return None  # pkg:// and the like: leave the check to Hydra
            else:
                dirs.append(Path(item))
    return dirs


def _env_file(name: str, dirs: list[Path]) -> Path | None:
    for d in dirs:
        for ext in (".yaml", ".yml"):
            f = d / "env" / f"{name}{ext}"
            if f.is_file():
                return f
    return None


def precheck_env(argv: list[str]) -> None:
    """Fail with one line on an unknown ``env=`` choice or an env file that is not valid YAML."""
    import yaml

    choice = None
    for a in argv:
        m = re.match(r"^\+{0,2}env=(.*)$", a)
        if m:
            choice = m.group(1).strip().strip("'\"")
    extra = _searchpath_dirs(argv)
    if choice is None or extra is None or not re.fullmatch(r"[\w.\-/]+", choice):
        return  # default env, a sweep (a,b) or an exotic search path: Hydra handles it
    dirs = [CONF_DIR] + extra
    f = _env_file(choice, dirs)
    if f is None:
        names = sorted({p.stem for d in dirs for p in (d / "env").glob("*.y*ml")})
        where = ", ".join(str(d / "env") for d in dirs)
        raise LayoutError(f"env={choice}: no {choice}.yaml in {where}; available: {', '.join(names) or 'none'}"
                          + ("" if extra else "; for a layout outside the repo add "
                             "'hydra.searchpath=[file:///abs/dir]' with /abs/dir/env/<name>.yaml"))
    try:
        yaml.safe_load(f.read_text())
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise LayoutError(f"{f}: not valid YAML{line}: {getattr(e, 'problem', None) or e}") from None


def env_source(choice: str) -> str | None:
    """Path of the env YAML Hydra composed (for error messages naming the user's file)."""
    try:
        rt = HydraConfig.get().runtime
        dirs = [Path(s.path) for s in rt.config_sources if s.schema == "file"]
    except Exception:  # noqa: BLE001
        return None
    f = _env_file(choice, dirs)
    return str(f) if f is not None else None


# ---------------------------------------------------------------------------------------------
# the job


def _instantiate(node: DictConfig, group: str):
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    try:
        return instantiate(node)
    except InstantiationException as e:
        cause = e.__cause__ or e
        raise OdgError(f"{group}: cannot build {node.get('_target_', '?')}: {str(cause).splitlines()[0]}") from None


def _layout(cfg: DictConfig):
    from odg.sim.layout import layout_from_cfg

    node = OmegaConf.to_container(cfg.env, resolve=True)
    if not isinstance(node, dict):
        raise LayoutError(f"env: expected a mapping, got {type(node).__name__}")
    choice = None
    try:
        choice = HydraConfig.get().runtime.choices.get("env")
    except Exception:  # noqa: BLE001
        pass
    src = env_source(choice) if choice else None
    if src and "_source" not in node:
        node["_source"] = src
    return layout_from_cfg(node)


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
    layout = _layout(cfg)
    from odg.eval.episode import build_map
    from odg.planning.report import map_figure, segments_figure
    from odg.sim.world import World

    mapper = _instantiate(cfg.mapper.overhead, "mapper.overhead")
    planner = _instantiate(cfg.planner, "planner")
    segmenter = _instantiate(cfg.segmenter, "segmenter")
    robot = _instantiate(cfg.robot, "robot")
    camera = _instantiate(cfg.camera, "camera")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / ".write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise OdgError(f"output dir {out_dir} is not writable ({e.strerror}); set hydra.run.dir=<a writable dir>") from None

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
    with user_errors():
        precheck_env(sys.argv[1:])
    sys.argv = _argv_with_default_run_dir(sys.argv)
    main()
