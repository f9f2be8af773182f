"""odg entry point: one episode, or a Hydra multirun of them.

    python run.py method=odg_full env=randobs                  # one episode (path=1 seed=0)
    python run.py -m method=nomad,navidiffusor,odg_noca,odg_full env=noobs,randobs path=1,2,3 seed=0,1,2
    python run.py -m +sweep=paper hydra/launcher=joblib        # the paper protocol, 2 local workers

Each episode writes ``episode.json``, ``map.npz`` and ``trajectory.png`` into its run dir; a
rerun skips every episode whose complete record (same config hash) exists. Every config value is
checked before anything is built (odg/schema.py); in a multirun a bad cell fails alone, with one
line, and the sweep exits 2 after the other cells ran.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT))

import hydra  # noqa: E402
from hydra.core.hydra_config import HydraConfig  # noqa: E402
from omegaconf import DictConfig, OmegaConf  # noqa: E402

import odg.config  # noqa: E402,F401  (registers resolvers)
from odg.cli import cell_failures, ensure_writable_dir, guard_cli, user_errors  # noqa: E402
from odg.errors import OdgError  # noqa: E402


def _line(rec: dict) -> str:
    return (f"[episode] {rec['method']} {rec['env']} path={rec['path']} seed={rec['seed']}: "
            f"success={int(rec['success'])} closeness={rec['closeness_m']:.3f} m collided={int(rec['collided'])} "
            f"spl={rec['spl']:.3f} length={rec['path_length_m']:.2f}/{rec['shortest_path_m']:.2f} m "
            f"steps={rec['steps']} sim={rec['sim_time_s']:.1f}s wall={rec['wall_time_s']:.1f}s"
            + (f" failure={rec['failure']['stage']} (no path on the sensed map)" if rec.get("failure") else ""))


def _scene_or_unplanned(parts, path: int, seed: int):
    """The episode's scene, and None; or, where sensors that err leave the map without a path
    (their noise closed a passage or covered the start), the scene on the true map with those
    sensors' record, and the failure: the episode then records a robot that never left the start.
    A layout that has no path on the true map either is still the user's error."""
    from dataclasses import replace

    from odg.errors import PlanningError
    from odg.eval.episode import map_frames

    try:
        return parts.scene(path, episode_seed=seed), None
    except PlanningError as e:
        if parts.sensors is None or parts.sensors.ideal:
            raise
        scene = replace(parts, sensors=None).scene(path, episode_seed=seed)  # raises if the layout is at fault
        sens = parts.sensors.episode(seed)  # the same draws as the failed attempt: its record and its map
        sensed = [sens.overhead_frame(frame) for frame in scene.overhead]
        scene.sensors, scene.grid = sens, map_frames(sensed, scene.layout, parts.mapper)  # map.npz: the map that had no path
        return scene, {"stage": "map", "error": str(e)}


def run(cfg: DictConfig, out_dir: Path) -> dict:
    from odg.config import result_hashes
    from odg.factory import build_method, build_parts
    from odg.eval.episode import run_episode, unplanned_result
    from odg.eval.records import check_record, load_complete_record, remove_stale_temps, write_json_atomic
    from odg.eval.report import build_record, save_outputs
    from odg.eval.media import MediaRequest

    h, legacy = result_hashes(cfg)  # a record made before checkpoints were hashed by digest still counts
    media = MediaRequest.of(cfg)  # video=true, logger=rerun: drawn after the episode
    if cfg.get("resume", True):
        done = load_complete_record(out_dir, (h, legacy))
        drawn = None if done is None else media.complete_from_disk(out_dir, done)  # None: no saved streams
        if drawn is not None:
            for line in drawn:
                print(line, flush=True)
            print(_line(done) + " (done before: skipped)", flush=True)
            return done
    ensure_writable_dir(out_dir)
    remove_stale_temps(out_dir)  # .episode.json.*.tmp of a writer killed mid-write
    t0 = time.perf_counter()
    parts = build_parts(cfg)
    method = build_method(cfg, parts)  # the policy is loaded unless a local planner drives (method=mppi)
    scene, failure = _scene_or_unplanned(parts, int(cfg.path), int(cfg.seed))
    observer = media.observer(parts)  # records video / Rerun streams only when asked
    try:
        if failure is None:
            result = run_episode(scene, method, parts.settings, seed=int(cfg.seed), observer=observer)
        else:
            result = unplanned_result(scene, parts.settings)
    finally:
        scene.world.close()
    rec = build_record(cfg, h, scene, result, wall_total_s=time.perf_counter() - t0)
    if failure is not None:  # the robot had no path: none is drawn, and the record says why
        rec.update(failure=failure, planned_path=[], breakpoints=[], headings_deg=[])
    check_record(rec)  # the last line of defence: no NaN or inf metric is ever written
    save_outputs(out_dir, rec, scene, plot=bool(cfg.get("plot", True)))
    if cfg.logger.get("wandb"):
        from odg.eval.wandb_log import log_episode

        log_episode(cfg, rec, out_dir)
    write_json_atomic(out_dir / "episode.json", rec)  # its presence marks the episode done
    if media.wanted:  # after the record: if drawing fails, a rerun draws from the saved streams
        for line in media.write(out_dir, rec, scene.grid, observer.streams()):
            print(line, flush=True)
    print(_line(rec), flush=True)
    return rec


@hydra.main(version_base="1.3", config_path="conf", config_name="config")
def main(cfg: DictConfig) -> float:
    from hydra.types import RunMode

    hc = HydraConfig.get()
    # a multirun cell that fails prints its line and lets the sweep go on (see odg.cli.user_errors)
    cell = hc.job.override_dirname if hc.mode == RunMode.MULTIRUN else None
    with user_errors(cell=cell):
        from odg.numerics_env import apply_numerics_env
        from odg.schema import validate_config

        apply_numerics_env(cfg.get("numerics_env"))  # before anything loads torch (numerics=portable)
        from odg.sim.layout import layout_from_cfg

        validate_config(cfg)  # every value, before any world, torch model or simulator is built
        layout_from_cfg(cfg.env).path(int(cfg.path))  # a bad layout or path fails fast, before torch loads
        rec = run(cfg, Path(hc.runtime.output_dir))
        return float(rec["closeness_m"]) if not math.isnan(rec["closeness_m"]) else float("inf")
    return float("inf")  # this cell failed (its error line is printed); the sweep goes on


if __name__ == "__main__":
    guard_cli(ROOT / "conf")
    with cell_failures():  # exit code 2 after a sweep in which a cell failed
        main()
