"""Hydra callbacks: aggregate a finished (or partly finished) sweep into results.csv."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig


class WriteResultsCsv(Callback):
    """On multirun end, write ``<sweep dir>/results.csv`` from the complete records below it."""

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        import warnings

        from odg.analysis.results import collect_records, write_results_csv

        sweep = Path(config.hydra.sweep.dir)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            records = collect_records(sweep)
        if records:
            path = write_results_csv(sweep, records)
            print(f"[sweep] {len(records)} episode records -> {path}", flush=True)
