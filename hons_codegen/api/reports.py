"""What the API's calls return: the CLI's reports as objects, with a table for Jupyter.

Each wraps the dict the CLI writes as JSON (``.data``, ``.to_json()``), exposes its top-level keys
as attributes (``rob.violating_cases``), and renders as an HTML table (``_repr_html_``) where every
value from the spec or a report is escaped.
"""

from __future__ import annotations

import html
import json
from collections.abc import Iterable
from typing import Any

import numpy as np

from hons_codegen.reports import Report, dumps, fmt, json_safe


def _cell(v: Any) -> str:
    if isinstance(v, (dict, list, tuple)):
        text = json.dumps(json_safe(v))
        return text if len(text) <= 160 else text[:157] + "..."
    return fmt(v, ".6g")  # the reports' one number format: never "-0", "-" for none


def html_table(head: Iterable[str], rows: Iterable[Iterable[Any]], caption: str = "") -> str:
    """A plain HTML table; every cell escaped (spec text never reaches the page as markup)."""
    out = ["<table>"]
    if caption:
        out.append(f"<caption style='text-align:left'>{html.escape(caption)}</caption>")
    out.append("<tr>" + "".join(f"<th style='text-align:left'>{html.escape(h)}</th>" for h in head) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(f"<td style='text-align:left'>{html.escape(_cell(c))}</td>" for c in r) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


class DictReport:
    """A report dict with attribute access, JSON and an HTML table of its top-level figures."""

    title = "report"

    def __init__(self, data: dict, text: str = "") -> None:
        self.data = data
        self.text = text  # what the CLI prints for the same run

    def __getattr__(self, key: str) -> Any:
        data = self.__dict__.get("data")
        if data is not None and key in data:
            return data[key]
        raise AttributeError(f"{type(self).__name__} has no {key!r}; keys: {', '.join(data or {})}")

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def keys(self) -> list[str]:
        return list(self.data)

    def to_json(self) -> str:
        return dumps(self.data)

    def rows(self) -> list[tuple[str, Any]]:
        return [(k, v) for k, v in self.data.items() if not isinstance(v, dict) or len(v) <= 6]

    def _repr_html_(self) -> str:
        return html_table(["", "value"], self.rows(), f"{self.title}: {self.data.get('name', '')}")

    def __repr__(self) -> str:
        head = ", ".join(f"{k}={_cell(v)}" for k, v in self.rows()[:8] if not isinstance(v, (dict, list)))
        return f"<{type(self).__name__} {head}>"


class VerifyReport:
    """``design.verify()``: the results, the verdicts, the exit code verify would return."""

    def __init__(self, report: Any, text: str) -> None:
        self.report = report
        self.text = text  # the table `hons-codegen verify -v` prints

    @property
    def exit_code(self) -> int:
        return int(self.report.exit_code)

    @property
    def results(self) -> list:
        """Each with id, instance, status, kind, method, detail, worst, holds_on (verify.registry.Result)."""
        return list(self.report.results)

    @property
    def counts(self) -> dict[str, int]:
        return dict(self.report.counts)

    def to_dict(self) -> dict:
        return Report(self.report).data

    def to_json(self) -> str:
        return Report(self.report).to_json()

    def _repr_html_(self) -> str:
        rows = [(r.name, r.status, r.eq, r.kind, r.detail) for r in self.report.results]
        c = self.counts
        cap = (f"verify {self.report.spec.name}: exit {self.exit_code}; " + ", ".join(f"{v} {k}" for k, v in c.items()))
        return html_table(["check", "status", "eq", "method", "result"], rows, cap)

    def __repr__(self) -> str:
        c = ", ".join(f"{k} {v}" for k, v in self.counts.items())
        n = len(self.report.results)
        return f"<VerifyReport {self.report.spec.name}: {n} results ({c}), exit {self.exit_code}>"


class SimulationRun(DictReport):
    """``design.simulate()``: the trajectory as numpy arrays and the report the CLI's --json writes."""

    title = "simulate"

    def __init__(self, spec: Any, trajectory: Any, report: dict, viability: dict, text: str) -> None:
        super().__init__(report, text)
        self.spec, self.trajectory, self._viability = spec, trajectory, viability

    @property
    def report(self) -> dict:
        return self.data

    @property
    def t(self) -> np.ndarray:
        return np.asarray(self.trajectory.t)

    @property
    def x(self) -> np.ndarray:
        """One column per state, in the spec's order."""
        return np.column_stack([self.trajectory.col(s.name) for s in self.spec.states])

    @property
    def u(self) -> np.ndarray:
        return np.asarray(self.trajectory.col("u"))

    @property
    def theta(self) -> np.ndarray:
        return np.column_stack([self.trajectory.col(f"theta_{i + 1}") for i in range(self.spec.n)])

    def plot(self, out_dir: str | None = None):
        """The overview figure (every state with its bounds, u with saturation shaded); with
        ``out_dir`` every PNG ``simulate --plots`` writes, and their paths."""
        from hons_codegen.simulate.plots import overview_figure, write_plots

        if out_dir is not None:
            return write_plots(self.spec, self.trajectory, out_dir, self._viability)
        return overview_figure(self.spec, self.trajectory)

    def rows(self) -> list[tuple[str, Any]]:
        d = self.data
        te = d.get("tracking_error", {})
        out = [("status", d.get("status")), ("mode", d.get("mode")), ("horizon (s)", d.get("horizon")),
               (f"max |y - y_d| (t >= {_cell(te.get('after'))} s)", te.get("max")), ("rms |y - y_d|", te.get("rms")),
               ("settling time (s)", d.get("settling_time") if d.get("settling_time") is not None else "not reached"),
               ("max |u|", d.get("max_abs_u")), ("fixed-time bound T (76) (s)", d.get("bound_T")),
               ("passed", d.get("passed"))]
        out += [(f"violations {k}", v.get("count")) for k, v in d.get("violations", {}).items()]
        return out

    def __repr__(self) -> str:
        d = self.data
        return (f"<SimulationRun {d.get('name')}: {d.get('mode')}, {len(self.t)} samples over "
                f"{_cell(d.get('horizon'))} s, {d.get('status')}, passed={d.get('passed')}>")


class RobustReport(DictReport):
    title = "robust"

    def rows(self) -> list[tuple[str, Any]]:
        keys = ("cases", "seed", "violating_cases", "worst_margin", "error_max", "error_rms", "max_abs_u",
                "saturated_fraction", "passed", "wall_s")
        return [(k, self.data.get(k)) for k in keys if k in self.data]


class TuneReport(DictReport):
    title = "tune"


class MappingsReport(DictReport):
    """``design.mappings()``: one piece of advice per constrained state and one for the spec."""

    title = "mappings"

    def _repr_html_(self) -> str:
        adv = self.data.get("advice", {})
        rows = [(a["state"], a["use"], a["why"]) for a in adv.get("states", [])]
        rows.append(("spec", adv.get("spec", {}).get("use"), adv.get("spec", {}).get("why")))
        return html_table(["state", "use", "why"], rows, f"mappings: {self.data.get('name', '')}")

    def __repr__(self) -> str:
        return self.text or super().__repr__()


class CompareReport(DictReport):
    title = "compare"

    def _repr_html_(self) -> str:
        rows = []
        for r in self.data.get("mappings", {}).values():
            rows.append((r["mapping"], r["eq"], r["applicable"], r.get("status", "not run"), r.get("error_max"),
                         r.get("max_abs_u"), r.get("why", "")))
        return html_table(["mapping", "eq", "applicable", "status", "error_max", "max |u|", "why"], rows,
                          f"compare: {self.data.get('name', '')}")
