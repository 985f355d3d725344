"""Robustness of a design over the spec's deployment set: many cases, scale-out, margins, the report.

One case (its draws from (seed, index) alone, and its run through the generated C) is
``simulate.cases`` and ``simulate.evaluate``, the layer below, so ``simulate --case K`` replays it
without importing this package; ``runner`` maps cases over Dask (or serially) and aggregates the report.
"""
