"""Guidance-weight sensitivity figure from a ``+sweep=guidance`` sweep.

    python runners/sensitivity.py multirun/guidance [--out DIR]
    python runners/sensitivity.py docs/results/guidance/records.jsonl.gz --out DIR   # from the archive

Writes ``sensitivity.png`` (SR, SPL, CR and closeness as heatmaps over w x eta, means over all
envs, paths and seeds of each cell) and ``sensitivity.csv`` into ``--out`` (default: the sweep
dir, or the archive's folder).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path, help="sweep dir, or its records.jsonl.gz archive")
    ap.add_argument("--out", type=Path, default=None, help="output dir (default: the sweep dir or the archive's folder)")
    a = ap.parse_args(argv)
    out_dir = a.out or (a.sweep_dir.parent if a.sweep_dir.is_file() else a.sweep_dir)
    with user_errors():
        import numpy as np
        import pandas as pd
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from odg.analysis.results import load_sweep_records

        recs = load_sweep_records(a.sweep_dir)
        rows = [{"method": r["method"], "w": r["config"]["guidance"].get("weight"),
                 "eta": r["config"]["guidance"].get("step_size"), "success": float(r["success"]),
                 "spl": r["spl"], "collided": float(r["collided"]), "closeness_m": r["closeness_m"]} for r in recs]
        df = pd.DataFrame(rows).dropna(subset=["w", "eta"])
        agg = df.groupby(["method", "w", "eta"]).agg(n=("success", "size"), SR=("success", "mean"), SPL=("spl", "mean"),
                                                       CR=("collided", "mean"), Clo=("closeness_m", "mean")).reset_index()
        out_dir.mkdir(parents=True, exist_ok=True)
        agg.to_csv(out_dir / "sensitivity.csv", index=False)
        methods = sorted(agg.method.unique())
        fig = Figure(figsize=(13, 3.2 * len(methods)))
        FigureCanvasAgg(fig)
        for i, m in enumerate(methods):
            sub = agg[agg.method == m]
            ws, etas = sorted(sub.w.unique()), sorted(sub.eta.unique())
            for j, (col, cmap) in enumerate((("SR", "Greens"), ("SPL", "Greens"), ("CR", "Reds"), ("Clo", "Reds"))):
                ax = fig.add_subplot(len(methods), 4, 4 * i + j + 1)
                grid = np.full((len(ws), len(etas)), np.nan)
                for _, r in sub.iterrows():
                    grid[ws.index(r.w), etas.index(r.eta)] = r[col]
                im = ax.imshow(grid, origin="lower", cmap=cmap, aspect="auto")
                for (y, x), v in np.ndenumerate(grid):
                    ax.text(x, y, f"{v:.2f}", ha="center", va="center", fontsize=8)
                ax.set_xticks(range(len(etas)), [f"{e:g}" for e in etas])
                ax.set_yticks(range(len(ws)), [f"{w:g}" for w in ws])
                ax.set_xlabel("η (step size)")
                ax.set_ylabel("w (weight)")
                ax.set_title(f"{m}: {col if col != 'Clo' else 'closeness [m]'}")
                fig.colorbar(im, ax=ax, fraction=0.046)
        fig.tight_layout()
        out = out_dir / "sensitivity.png"
        fig.savefig(out, dpi=110)
        print(agg.to_string(index=False))
        print(f"[sensitivity] {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
