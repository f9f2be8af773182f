# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # ODG-NoMaD — sweep analysis
#
# Loads `results.csv` of a sweep directory (env var `ODG_SWEEP_DIR`, default `multirun/paper`),
# shows paper Tables 1 and 2 (`odg.analysis.tables`) and a summary plot (success rate and mean goal
# closeness per method and env), saved as `summary.png` in the sweep dir.
# If `results.csv` is missing it is built from the sweep's `episode.json` records.
#
# Open as a notebook with `jupytext --to notebook notebooks/analysis.py` or run it as a script.

# %%
import os
import sys
from pathlib import Path

try:
    import odg  # noqa: F401
except ImportError:  # not installed: find the repo root above the working directory
    for _p in [Path.cwd(), *Path.cwd().parents]:
        if (_p / "odg" / "__init__.py").is_file():
            sys.path.insert(0, str(_p))
            break

import matplotlib

if "ipykernel" not in sys.modules:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from odg.analysis.results import read_results_csv, write_results_csv
from odg.labels import METHOD_TEXT, ordered_envs, ordered_methods
from odg.analysis.tables import summary_text, table_markdown
from odg.render.trajectories import METHOD_COLORS, method_color

SWEEP_DIR = Path(os.environ.get("ODG_SWEEP_DIR", "multirun/paper"))
csv_path = SWEEP_DIR / "results.csv"
if not csv_path.is_file():
    csv_path = write_results_csv(SWEEP_DIR)
df = read_results_csv(csv_path)
print(f"{len(df)} episodes from {csv_path}")


def show_markdown(text: str) -> None:
    try:
        from IPython import get_ipython
        from IPython.display import Markdown, display

        if get_ipython() is not None:
            display(Markdown(text))
            return
    except ImportError:
        pass
    print(text)


# %% [markdown]
# ## Tables 1 and 2

# %%
envs = ordered_envs(df["env"].unique())
for env in envs:
    show_markdown(table_markdown(df, env))
print(summary_text(df))

# %% [markdown]
# ## Summary plot: success rate and mean goal closeness per method and env

# %%
methods = ordered_methods(df["method"].unique())
stats = df.groupby(["env", "method"]).agg(sr=("success", "mean"), clo=("closeness_m", "mean"))
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
width = 0.8 / max(len(methods), 1)
x = np.arange(len(envs))
extra = 0
for i, m in enumerate(methods):
    color = METHOD_COLORS.get(m)
    if color is None:
        color = method_color(m, extra)
        extra += 1
    for ax, col in zip(axes, ("sr", "clo")):
        vals = [stats[col].get((e, m), np.nan) for e in envs]
        ax.bar(x + (i - (len(methods) - 1) / 2) * width, vals, width, color=color,
               label=METHOD_TEXT.get(m, m))
for ax, title, ylabel in zip(axes, ("Success rate ↑", "Mean goal closeness ↓"), ("SR", "closeness [m]")):
    ax.set_xticks(x)
    ax.set_xticklabels(envs)
    ax.set_title(title)
    ax.set_ylabel(ylabel)
axes[0].set_ylim(0, 1.05)
axes[0].legend(fontsize=7)
fig.tight_layout()
summary_png = SWEEP_DIR / "summary.png"
fig.savefig(summary_png, dpi=120)
print(f"saved {summary_png}")
if "ipykernel" not in sys.modules:
    plt.close(fig)
