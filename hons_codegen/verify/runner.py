"""`hons-codegen verify SPEC`: run every check, print a table, write JSON / JUnit, set the exit code.

Exit 0 when no check fails (a result that holds only on a stated set is a warning), 1 when one
fails (or, with --strict, when one holds only on a set), 2 for bad input (the CLI prints
SpecErrors). The report keeps apart what the boundedness / constraint guarantee rests on and
what only the fixed-time settling claim needs.
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
import textwrap
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field

from hons_codegen import __version__
from hons_codegen.derive.fixedtime import least_settling_time, residual_set, settling_bound
from hons_codegen.derive.load import load_spec
from hons_codegen.errors import SpecErrors
from hons_codegen.reports import Report as JsonReport
from hons_codegen.reports import write_report
from hons_codegen.spec.model import Spec
from hons_codegen.verify.registry import (
    CONSTRAINTS,
    ERRATUM,
    FAIL,
    GUARANTEE_TITLES,
    HOLDS_ON,
    NOT_RUN,
    PAPER,
    PASS,
    SETTLING,
    Result,
    Subject,
    run_all,
)

# The steps the settling bound (76) rests on, beyond everything the constraint guarantee needs.
SETTLING_CHAIN = ("law.young-phi", "law.fuzzy-young", "law.young-eps", "law.adaptive", "step.41", "step.46",
                  "lemma.3-7", "lemma.3-8", "lemma.4-9", "lemma.5-11", "bound.64", "thm.65-67", "thm.66", "thm.68",
                  "lemma.4-10", "thm.70", "thm.73", "lemma.1")
ASSUMED = ("Lemma 2: the fuzzy system approximates f_bar_i only on a compact set of its inputs Z_i; the argument "
           "assumes the inputs stay in it (not checkable from the spec)",
           "Lemma 2 inputs: f_bar_i depends on x_(i+1)..x_n (through F_i), but the basis uses only Z_i = [x_1..x_i, "
           "xi_i, y_d..y_d^(i-1), theta_i] ((45), (54); (40) writes Omega(Z_1) with the full state): the bound "
           "|eps_i| <= epsbar_i is an assumption on the closed loop, not a consequence of Lemma 2",
           "viability: the plant can follow y_d inside the constraint sets (the paper's argument presumes it; "
           "`hons-codegen simulate` checks it, verify does not)",
           "Assumption 1 for the true plant (g_lower <= g_n): checked only for the spec's nominal plant "
           "(plant.g-lower)")
_MARK = {PASS: "ok", FAIL: "FAIL", HOLDS_ON: "WARN", NOT_RUN: "SKIP", ERRATUM: "note"}


@dataclass
class Report:
    spec: Spec
    results: list[Result]
    fixed_time: dict
    strict: bool
    seconds: float
    counts: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.counts = {s: sum(1 for r in self.results if r.status == s) for s in _MARK}

    @property
    def over_budget(self) -> list[str]:
        return sorted({r.name for r in self.results if r.budget_exceeded})

    @property
    def exit_code(self) -> int:
        if self.counts[FAIL] or (self.strict and self.counts[HOLDS_ON]) or self.over_budget:
            return 1
        return 0

    def as_dict(self) -> dict:
        s = self.spec
        return {"tool": f"hons-codegen {__version__}", "spec": s.file, "sha256": s.source_sha256, "name": s.name,
                "strict": self.strict, "exit_code": self.exit_code, "seconds": round(self.seconds, 3),
                "summary": self.counts, "guarantees": {g: self.verdict(g) for g in (CONSTRAINTS, SETTLING)},
                "checks": [r.as_dict() for r in self.results], "fixed_time": self.fixed_time,
                "assumed": list(ASSUMED)}

    def verdict(self, guarantee: str) -> dict:
        """A guarantee holds when its checks (and for settling, the constraint ones too) pass."""
        gs = (CONSTRAINTS,) if guarantee == CONSTRAINTS else (CONSTRAINTS, SETTLING)
        rs = [r for r in self.results if r.guarantee in gs]
        failed = sorted({r.name for r in rs if r.status == FAIL})
        only_on = sorted({r.name for r in rs if r.status == HOLDS_ON})
        not_run = sorted({r.name for r in rs if r.status == NOT_RUN})
        over = any(r.budget_exceeded for r in rs)
        state = ("not established" if failed else "not established (checks over budget)" if over
                 else ("holds only on stated sets" if only_on else "holds"))
        return {"title": GUARANTEE_TITLES[guarantee], "state": state, "failed": failed, "holds_only_on": only_on,
                "not_run": not_run}


def settling_times(spec: Spec) -> dict[str, float]:
    """T (76) and the least bound of the same inequality: the fixed-time figures of a design (what
    ``tune`` reports before and after)."""
    sb = settling_bound(spec)
    return {"T_paper_76": float(sb.T),
            "T_least_aldana_lopez_2019": float(least_settling_time(sb.eta * sb.lambda1, sb.eta * sb.lambda2,
                                                                   sb.r1, sb.r2)),
            "T_least_without_Delta": float(least_settling_time(sb.lambda1, sb.lambda2, sb.r1, sb.r2))}


def fixed_time_section(spec: Spec, results: list[Result]) -> dict:
    sb = settling_bound(spec)
    rs = residual_set(spec, sb)
    eta = sb.eta
    status = {}
    for r in results:
        if r.id in SETTLING_CHAIN:
            prev = status.get(r.id, PASS)
            order = [PASS, ERRATUM, NOT_RUN, HOLDS_ON, FAIL]
            status[r.id] = max(prev, r.status, key=order.index)
    return {
        "r1": str(sb.r1), "r2": str(sb.r2), "eta": str(eta), "v": [str(v) for v in spec.analysis["v"]],
        "lambda1": float(sb.lambda1), "lambda2": float(sb.lambda2),
        **settling_times(spec),
        "Delta": str(rs.Delta), "Delta_known_part": float(sb.delta_known),
        "residual_set_75": f"V <= {rs.V_bound}",
        "e_bounds_77": [f"|e_{i + 1}| <= {b}" for i, b in enumerate(rs.e_bound)],
        "theta_tilde_bounds_78": [f"|Theta~_{i + 1}| <= {b}" for i, b in enumerate(rs.theta_tilde_bound)],
        "unknowns": {"epsbar_j": "fuzzy approximation error bound of step j (Lemma 2)",
                     "Theta_j": "true weight norm ||Upsilon_j||^2",
                     "c_68": "constant (68) needs on the bounded set X <= Xbar: max(0, Xbar^r2 - Xbar); "
                             "0 in the paper"},
        "depends_on": [{"id": k, "status": status.get(k, NOT_RUN)} for k in SETTLING_CHAIN],
    }


def build_report(spec: Spec, strict: bool = False, subject: Subject | None = None, budget: float | None = None,
                 progress: Callable[[int, int, str], None] | None = None, early=None) -> Report:
    t0 = time.perf_counter()
    subj = subject or Subject.of(spec)
    results = run_all(subj, budget=budget, progress=progress, early=early)
    ft = fixed_time_section(spec, results)
    return Report(spec, results, ft, strict, time.perf_counter() - t0)


class _Progress:
    """``[k/N] check`` on one rewritten stderr line, only on a terminal and not under --quiet."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.width = 0

    def __call__(self, k: int, total: int, cid: str) -> None:
        if not self.enabled:
            return
        text = f"verify: [{k + 1}/{total}] {cid}"
        sys.stderr.write("\r" + text.ljust(self.width))
        sys.stderr.flush()
        self.width = len(text)

    def done(self) -> None:
        if self.enabled and self.width:
            sys.stderr.write("\r" + " " * self.width + "\r")
            sys.stderr.flush()


# ---------------------------------------------------------------- terminal

def render_table(rep: Report, width: int | None = None, verbose: bool = False) -> str:
    """The terminal table; a long result is cut to the width unless ``verbose`` (verify -v), which
    wraps every line in full."""
    width = width or max(100, min(160, shutil.get_terminal_size((120, 20)).columns))
    s = rep.spec
    out = [f"hons-codegen verify {s.file} (sha256 {s.source_sha256[:12]}): {s.name}, n = {s.n}, "
           f"p = {s.p}, r2 = {s.r2}, horizon {float(s.horizon):g} s"]
    for g in (CONSTRAINTS, SETTLING, PAPER):
        rows = [r for r in rep.results if r.guarantee == g]
        if not rows:
            continue
        out += ["", f"== {GUARANTEE_TITLES[g]}", f"{'':4}  {'check':40} {'eq':18} {'method':15} result"]
        for r in rows:
            kind = r.kind.replace("exact symbolic", "exact").replace("interval (rigorous numeric)", "interval")
            head = f"{_MARK[r.status]:4}  {r.name[:40]:40} {r.eq[:18]:18} {kind[:15]:15} "
            rest = width - len(head)
            long = len(r.detail) > rest
            if verbose and long:  # every word of the result, wrapped under its column
                more = textwrap.TextWrapper(width=width, initial_indent=head, subsequent_indent=" " * len(head),
                                            break_on_hyphens=False, break_long_words=False)
                out += more.wrap(r.detail)
            else:
                out.append(head + (r.detail if not long else r.detail[: max(10, rest - 3)] + "..."))
            if r.status in (FAIL, HOLDS_ON, NOT_RUN, ERRATUM) and (long or verbose):
                wrap = textwrap.TextWrapper(width=width, initial_indent=" " * 6, subsequent_indent=" " * 8)
                if not verbose:
                    out += wrap.wrap(f"result: {r.detail}")
                if r.holds_on:
                    out += wrap.wrap(f"holds only on: {r.holds_on}")
                if r.worst:
                    out += wrap.wrap(f"worst: {r.worst}")
                if r.status != ERRATUM:
                    out += wrap.wrap(f"method: {r.method}")
    ft = rep.fixed_time
    out += ["", "== fixed-time result (Lemma 1, (73)-(78))",
            f"  lambda1 = {ft['lambda1']:.6g}, lambda2 = {ft['lambda2']:.6g}, r1 = {ft['r1']}, r2 = {ft['r2']}, "
            f"eta = {ft['eta']} (analysis constants)",
            f"  T (76), the paper's bound:                                 {ft['T_paper_76']:.6g} s",
            f"  least bound for the same inequality (Aldana-Lopez 2019): {ft['T_least_aldana_lopez_2019']:.6g} s "
            f"(eta = {ft['eta']}; {ft['T_least_without_Delta']:.6g} s with eta = 1, i.e. Delta = 0)",
            f"  residual set (75): {ft['residual_set_75']}"]
    wrap = textwrap.TextWrapper(width=width, initial_indent="  ", subsequent_indent="      ")
    out += wrap.wrap(f"Delta = {ft['Delta']}  (epsbar_j, Theta_j unknown; c_68 see thm.68)")
    chain = ft["depends_on"]
    bad = [f"{d['id']} ({d['status']})" for d in chain if d["status"] not in (PASS, ERRATUM)]
    out += wrap.wrap("rests on: " + ", ".join(d["id"] for d in chain) + (
        "; all hold" if not bad else "; not all hold: " + ", ".join(bad)))
    for text in ASSUMED:
        out += wrap.wrap(f"assumed: {text}")
    out += [""]
    for g in (CONSTRAINTS, SETTLING):
        v = rep.verdict(g)
        tail = ""
        if v["failed"]:
            tail = ": fails " + ", ".join(v["failed"])
        elif v["holds_only_on"]:
            tail = ": " + ", ".join(v["holds_only_on"])
        out.append(f"guarantee '{v['title']}': {v['state']}{tail}")
    out.append(summary_line(rep))
    return "\n".join(out)


def summary_line(rep: Report) -> str:
    """The table's last line: the counts, the time, the exit code."""
    c = rep.counts
    return (f"{len(rep.results)} results: {c[PASS]} pass, {c[FAIL]} fail, {c[HOLDS_ON]} hold only on a set"
            f"{' (failures under --strict)' if rep.strict else ' (warnings)'}, {c[NOT_RUN]} not run, {c[ERRATUM]} "
            f"errata notes; {rep.seconds:.1f} s; exit {rep.exit_code}")


# ---------------------------------------------------------------- JUnit

def junit_xml(rep: Report) -> ET.ElementTree:
    root = ET.Element("testsuites", name=f"hons-codegen verify {rep.spec.name}")
    tot = {"tests": 0, "failures": 0, "skipped": 0}
    for g in (CONSTRAINTS, SETTLING, PAPER):
        rows = [r for r in rep.results if r.guarantee == g]
        if not rows:
            continue
        suite = ET.SubElement(root, "testsuite", name=f"verify.{g}: {GUARANTEE_TITLES[g]}")
        props = ET.SubElement(suite, "properties")
        for k, v in (("spec", rep.spec.file), ("sha256", rep.spec.source_sha256), ("strict", str(rep.strict))):
            ET.SubElement(props, "property", name=k, value=v)
        n_fail = n_skip = 0
        for r in rows:
            tc = ET.SubElement(suite, "testcase", classname=f"hons_codegen.verify.{g}", name=r.name,
                               time=f"{r.seconds:.4f}")
            info = f"eq {r.eq}; method ({r.kind}): {r.method}\nresult: {r.detail}"
            if r.worst:
                info += f"\nworst: {r.worst}"
            if r.holds_on:
                info += f"\nholds only on: {r.holds_on}"
            if r.status == FAIL or (r.status == HOLDS_ON and rep.strict):
                n_fail += 1
                f = ET.SubElement(tc, "failure", message=r.detail[:500], type=r.status)
                f.text = info
            elif r.status == NOT_RUN:
                n_skip += 1
                ET.SubElement(tc, "skipped", message=r.detail[:500])
            else:
                so = ET.SubElement(tc, "system-out")
                so.text = ({HOLDS_ON: "WARNING (holds only on a stated set)\n", ERRATUM: "ERRATUM\n"}
                           .get(r.status, "") + info)
        suite.set("tests", str(len(rows)))
        suite.set("failures", str(n_fail))
        suite.set("errors", "0")
        suite.set("skipped", str(n_skip))
        suite.set("time", f"{sum(r.seconds for r in rows):.3f}")
        tot["tests"] += len(rows)
        tot["failures"] += n_fail
        tot["skipped"] += n_skip
    for k, v in tot.items():
        root.set(k, str(v))
    root.set("errors", "0")
    root.set("time", f"{rep.seconds:.3f}")
    return ET.ElementTree(root)


def _subject(spec: Spec, caller_text: str | None) -> Subject:
    """The checks' view; with --caller-signals the generated code reads those signals from the caller,
    and the checks that prove them over time say what the caller must guarantee (caller.signals)."""
    if caller_text is None and spec.caller_signals:  # the spec's codegen.caller_signals
        caller_text = ",".join(spec.caller_signals)
    if caller_text is None:
        return Subject.of(spec)
    from hons_codegen.codegen.emit import render
    from hons_codegen.codegen.options import Options, parse_caller_signals

    opts = Options(caller_signals=parse_caller_signals(caller_text, spec))
    return Subject.of(spec, caller=opts.caller_signals, render=lambda s: dict(render(s, opts).files))


def run(args: argparse.Namespace) -> int:
    json_path, junit_path = getattr(args, "json", None), getattr(args, "junit", None)
    to_stdout = json_path == "-"
    quiet = bool(getattr(args, "quiet", False)) or to_stdout
    try:
        spec = load_spec(args.spec)
    except SpecErrors as exc:
        _error_reports(args, exc, json_path, junit_path)
        raise
    subject = _subject(spec, getattr(args, "caller_signals", None))
    progress = _Progress(not quiet and sys.stderr.isatty())
    try:
        rep = build_report(spec, strict=bool(getattr(args, "strict", False)), subject=subject,
                           budget=getattr(args, "budget", None), progress=progress)
    finally:
        progress.done()
    if not JsonReport(rep).emit(json_path, args.spec):
        print(render_table(rep, verbose=bool(getattr(args, "verbose", False))))
    if junit_path:
        _write_junit(args.spec, junit_path, junit_xml(rep))
    return rep.exit_code


def verify_spec(path: str, strict: bool = False, caller_signals: str | None = None, early=None) -> Report:
    """verify's result object for the spec file at ``path`` (what ``tune`` judges its written spec by);
    ``early``: checks already run on the source spec (``verify.reuse.Early``), taken where their inputs are equal."""
    spec = load_spec(path)
    return build_report(spec, strict=strict, subject=_subject(spec, caller_signals), early=early)


def _write_junit(spec_file: str, path: str, tree: ET.ElementTree) -> None:
    ET.indent(tree)
    write_report(spec_file, "--junit", path, lambda fh: tree.write(fh, encoding="utf-8", xml_declaration=True))


_XML_BAD = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff\ud800-\udfff]")


def _xml_safe(text: str) -> str:
    """XML 1.0 cannot hold most control characters (nor lone surrogates): shown as U+XXXX."""
    return _XML_BAD.sub(lambda m: f"U+{ord(m.group()):04X}", text)


def _error_reports(args: argparse.Namespace, exc: SpecErrors, json_path: str | None, junit_path: str | None) -> None:
    """A bad spec still gets both reports, with each spec error as a failing case, so CI shows it."""
    file = str(args.spec)
    errors = [{"file": e.file, "line": e.line, "field": e.field, "message": e.message, "text": str(e)}
              for e in exc.errors]
    if json_path:
        doc = {"tool": f"hons-codegen {__version__}", "spec": file, "exit_code": 2, "spec_errors": errors,
               "summary": {s: 0 for s in _MARK} | {"spec_errors": len(errors)}, "checks": []}
        JsonReport(doc).emit(json_path, file)
    if junit_path:
        root = ET.Element("testsuites", name=f"hons-codegen verify {file}", tests=str(len(errors)),
                          failures=str(len(errors)), errors="0", skipped="0", time="0")
        suite = ET.SubElement(root, "testsuite", name="verify.spec: the spec file loads", tests=str(len(errors)),
                              failures=str(len(errors)), errors="0", skipped="0", time="0")
        props = ET.SubElement(suite, "properties")
        ET.SubElement(props, "property", name="spec", value=_xml_safe(file))
        for k, e in enumerate(exc.errors):
            where = f"{e.file}:{e.line}" if e.line else e.file
            label = f"spec[{e.field or 'file'}]" + (f"#{k + 1}" if len(exc.errors) > 1 else "")
            tc = ET.SubElement(suite, "testcase", classname="hons_codegen.verify.spec", name=_xml_safe(label), time="0")
            f = ET.SubElement(tc, "failure", message=_xml_safe(e.message[:500]), type="spec-error")
            f.text = _xml_safe(f"{where}: {e.field or '(file)'}: {e.message}")
        _write_junit(file, junit_path, ET.ElementTree(root))
