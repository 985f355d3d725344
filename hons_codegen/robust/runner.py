"""Run many cases: serially, on a local Dask cluster, or on a user's Dask scheduler.

A task is a chunk of case indices plus the spec's bytes; a worker loads the spec, builds the C
once (cached per worker process) and returns small per-case summaries. Workers therefore need
this package and a C compiler; nothing else travels. Results are put back in case order, so
serial and distributed runs of the same seed are identical.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Sequence
from contextlib import contextmanager
from typing import Any

from hons_codegen.simulate.cases import STATED, Scale
from hons_codegen.simulate.evaluate import CaseResult, Evaluator

# serial in process below this many runs, or on a machine of two cores or fewer: starting a
# cluster and building the C on every worker costs more than it saves there (bench_robust.py)
SERIAL_BELOW = 2000

_EVALUATORS: dict[str, Evaluator] = {}  # per process: spec sha256 -> built evaluator


def _evaluator(file: str, spec_bytes: bytes, plant_fmu: str | None = None) -> Evaluator:
    key = hashlib.sha256(spec_bytes).hexdigest() + (f"|{plant_fmu}" if plant_fmu else "")
    ev = _EVALUATORS.get(key)
    if ev is None:
        from hons_codegen.derive.load import load_spec_bytes

        ev = Evaluator(load_spec_bytes(file, spec_bytes), plant_fmu=plant_fmu)
        _EVALUATORS[key] = ev
    return ev


def run_chunk(file: str, spec_bytes: bytes, seed: int, indices: Sequence[int],
              design: dict | None = None, scale: Scale = STATED, plant_fmu: str | None = None) -> list[CaseResult]:
    """The task body: evaluate these cases of this spec (and design, when tuning; scaled set, margins;
    the user's plant FMU in place of the nominal plant)."""
    ev = _evaluator(file, spec_bytes, plant_fmu)
    return [ev.run_index(k, seed, design, scale) for k in indices]


def serial_by_default(runs: int, cores: int | None = None) -> bool:
    """No cluster unless asked for, when the work is small or the machine has two cores or fewer."""
    cores = (os.cpu_count() or 1) if cores is None else cores
    return cores <= 2 or runs < SERIAL_BELOW


def chunks(indices: Sequence[int], parts: int) -> list[list[int]]:
    size = max(1, -(-len(indices) // max(parts, 1)))
    return [list(indices[i:i + size]) for i in range(0, len(indices), size)]


@contextmanager
def dask_client(workers: int | None, scheduler: str | None):
    """A client of the user's scheduler, or of a LocalCluster on this machine (127.0.0.1 only)."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler, timeout="30s")
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0", silence_logs=40)  # no fixed port (8787 may be taken)
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


class Runner:
    """Evaluate case indices of one spec, serially (workers = 0) or as Dask tasks.

    ``workers=None`` (the default) is serial when ``serial_by_default(runs)``, else one worker per core;
    ``runs`` is how many closed-loop runs the command expects to make."""

    def __init__(self, file: str, spec_bytes: bytes, *, workers: int | None = None, scheduler: str | None = None,
                 progress: bool = True, runs: int = 0, plant_fmu: str | None = None) -> None:
        self.file, self.spec_bytes, self.plant_fmu = file, spec_bytes, plant_fmu
        if workers is None and scheduler is None and serial_by_default(runs):
            workers = 0
        self.workers, self.scheduler, self.progress = workers, scheduler, progress
        self._client_cm: Any = None
        self.client: Any = None

    def __enter__(self) -> Runner:
        if self.scheduler or self.workers != 0:
            self._client_cm = dask_client(self.workers, self.scheduler)
            self.client = self._client_cm.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._client_cm is not None:
            self._client_cm.__exit__(None, None, None)

    @property
    def parallelism(self) -> int:
        if self.client is None:
            return 1
        return max(1, sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()))

    def run(self, seed: int, indices: Sequence[int], design: dict | None = None,
            label: str = "cases", scale: Scale = STATED) -> list[CaseResult]:
        from hons_codegen.progress import bar as progress_bar

        bar = progress_bar(len(indices), label, "case", self.progress)
        out: dict[int, CaseResult] = {}
        try:
            if self.client is None:
                for part in chunks(indices, max(1, len(indices) // 8)):
                    for r in run_chunk(self.file, self.spec_bytes, seed, part, design, scale, self.plant_fmu):
                        out[r.index] = r
                        bar.update(1)
            else:
                from dask.distributed import as_completed

                futures = [self.client.submit(run_chunk, self.file, self.spec_bytes, seed, part, design, scale,
                                              self.plant_fmu, pure=False)
                           for part in chunks(indices, 4 * self.parallelism)]
                for fut in as_completed(futures):
                    for r in fut.result():
                        out[r.index] = r
                        bar.update(1)
        finally:
            bar.close()
        return [out[k] for k in indices]
