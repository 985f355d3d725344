"""Robustness of a design over the spec's deployment set: cases, one closed loop per case, scale-out.

``cases`` draws each case from (seed, index) alone, so a case is the same whether it runs first
or last, here or on another machine; ``evaluate`` runs one case through the generated C and
measures it; ``runner`` maps cases over Dask (or serially) and aggregates the report.
"""
