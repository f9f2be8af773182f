"""Paper figures from a sweep directory.

    python runners/figures.py multirun/paper [--out DIR]

Writes ``fig6_<env>_path<k>.png`` (trajectories of all methods and seeds on the overhead grid)
for every env/path in the sweep; the map comes from an episode's ``map.npz`` of that env; and
``fig5_guidance_samples.png`` / ``fig7_selection.png``, replayed from an odg_noca / odg_full
episode's per-step log (a figure that cannot be drawn is named in one ``warning:`` line on stderr).
Figures are produced by the functions in :data:`FIGURES` (each ``fn(ctx) -> list[Path]``).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402


@dataclass
class SweepContext:
    """What every figure function gets: the sweep dir, the output dir and the complete records
    (``episode.json`` dicts, each with ``_dir`` = its episode directory)."""

    sweep_dir: Path
    out_dir: Path
    records: list[dict]
    _grids: dict = field(default_factory=dict)

    def grid_for(self, env: str, path: int | None = None):
        """Occupancy grid of ``env`` from an episode's ``map.npz`` (same path preferred), or None."""
        key = (env, path)
        if key not in self._grids:
            from odg.mapping.grid import OccupancyGrid

            cands = [r for r in self.records if r.get("env") == env]
            cands.sort(key=lambda r: (path is not None and r.get("path") != path))
            grid = None
            for r in cands:
                npz = Path(r["_dir"]) / "map.npz"
                if npz.is_file():
                    try:
                        grid = OccupancyGrid.load_npz(npz)
                        break
                    except (OSError, ValueError, KeyError):
                        continue
            if grid is None:
                print(f"warning: no readable map.npz for env {env}; drawing without the grid",
                      file=sys.stderr)
            self._grids[key] = grid
        return self._grids[key]


def fig6_trajectories(ctx: SweepContext) -> list[Path]:
    """Paper Fig. 6: one PNG per env/path."""
    from odg.analysis.figures_trajectories import figure_for
    from odg.labels import ordered_envs

    written = []
    recs = [r for r in ctx.records if r.get("env") is not None and r.get("path") is not None]
    for env in ordered_envs({str(r["env"]) for r in recs}):
        for path in sorted({int(r["path"]) for r in recs if r["env"] == env}):
            fig = figure_for(env, path, ctx.records, ctx.grid_for(env, path))
            out = ctx.out_dir / f"fig6_{env}_path{path}.png"
            fig.savefig(out)
            written.append(out)
    return written


# ---------------------------------------------------------------------------------------------
# Figure functions, each ``fn(ctx: SweepContext) -> list[Path]``; main() runs them in order.
# ---------------------------------------------------------------------------------------------
def _has_log(rec: dict) -> bool:
    """Whether ``rec`` carries a per-step log of at least one control step (what Figs. 5/7 replay)."""
    log = rec.get("log")
    return isinstance(log, dict) and len(log.get("d_hat") or ()) > 0


def _pick(ctx: SweepContext, method: str, env_pref: tuple[str, ...]) -> dict | None:
    for env in env_pref:
        recs = [r for r in ctx.records if r.get("method") == method and r.get("env") == env and _has_log(r)]
        if recs:
            return sorted(recs, key=lambda r: (r["path"], r["seed"]))[0]
    return None


def _skipped(fig: str, ctx: SweepContext, methods: tuple[str, ...], envs: tuple[str, ...]) -> list[Path]:
    """Say in one line (stderr) why figure ``fig`` was not drawn; nothing is written."""
    names, where = "/".join(methods), "/".join(envs)
    have = [r for r in ctx.records if r.get("method") in methods]
    in_env = [r for r in have if r.get("env") in envs]
    if not have:
        why = f"the sweep has no {names} episode"
    elif not in_env:
        why = f"the sweep has no {names} episode in env {where}"
    else:
        why = (f"none of the {len(in_env)} {names} episode record(s) in env {where} has a per-step log "
               f"(a non-empty \"log\" in episode.json); rerun those episodes with the current run.py")
    print(f"warning: {fig} skipped: {why}", file=sys.stderr)
    return []


def fig5_guidance_samples(ctx: SweepContext) -> list[Path]:
    """Paper Fig. 5: samples before and after direction guidance, at a recorded odg_noca pose."""
    from odg.eval.replay import fig5_from_record

    rec = _pick(ctx, "odg_noca", ("noobs", "randobs")) or _pick(ctx, "odg_full", ("noobs", "randobs"))
    if rec is None:
        return _skipped("fig5", ctx, ("odg_noca", "odg_full"), ("noobs", "randobs"))
    out = ctx.out_dir / "fig5_guidance_samples.png"
    fig5_from_record(rec).savefig(out, dpi=130)
    return [out]


def fig7_selection_case(ctx: SweepContext) -> list[Path]:
    """Paper Fig. 7: the odg_full step whose selected heading deviates most from the desired one."""
    from odg.eval.replay import fig7_from_record

    rec = _pick(ctx, "odg_full", ("randobs", "noobs"))
    if rec is None:
        return _skipped("fig7", ctx, ("odg_full",), ("randobs", "noobs"))
    fig = fig7_from_record(rec)
    if fig is None:  # not reached: _pick only returns records with logged steps
        print("warning: fig7 skipped: the picked record's per-step log has no steps", file=sys.stderr)
        return []
    out = ctx.out_dir / "fig7_selection.png"
    fig.savefig(out, dpi=130)
    return [out]


FIGURES = [
    fig6_trajectories,
    fig5_guidance_samples,
    fig7_selection_case,
]


def episode_contacts(episode_dir: Path, out_dir: Path) -> Path:
    """One episode's trajectory on its map with every contact point (by body kind; impacts
    filled, grazes hollow, labelled with the control step)."""
    import json

    from odg.render.trajectories import save_episode_figure
    from odg.errors import OdgError
    from odg.mapping.grid import OccupancyGrid

    rec_path = Path(episode_dir) / "episode.json"
    try:
        rec = json.loads(rec_path.read_text())
    except (OSError, ValueError) as e:
        raise OdgError(f"{rec_path}: cannot read the episode record ({type(e).__name__})") from None
    grid_path = Path(episode_dir) / "map.npz"
    grid = OccupancyGrid.load_npz(grid_path) if grid_path.is_file() else None
    out_dir.mkdir(parents=True, exist_ok=True)
    return save_episode_figure(rec, grid, out_dir / "episode_contacts.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path, help="multirun sweep directory holding episode dirs")
    ap.add_argument("--out", type=Path, default=None, help="output dir (default: the sweep dir)")
    ap.add_argument("--episode", type=Path, default=None,
                    help="also draw this episode dir's trajectory with its contact points (episode_contacts.png)")
    args = ap.parse_args(argv)
    with user_errors():
        from odg.analysis.results import load_sweep_records

        if args.episode is not None:
            print(f"[figures] {episode_contacts(args.episode, args.out or args.episode)}")
            if args.sweep_dir == args.episode:
                return 0

        sweep = args.sweep_dir
        records = load_sweep_records(sweep)
        out = args.out or sweep
        out.mkdir(parents=True, exist_ok=True)
        ctx = SweepContext(sweep_dir=sweep, out_dir=out, records=records)
        for fn in FIGURES:
            for p in fn(ctx):
                print(f"[figures] {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
