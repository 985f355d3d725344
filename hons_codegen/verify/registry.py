"""The checks behind `hons-codegen verify`: what they look at, and the registry that runs them.

A check is a function of a ``Subject`` (the spec, its derivation and the mapping forms) that
yields ``Outcome``s, one per instance (a state, a piece, a step). Checks never read a file: a
mutation test builds a Subject with one quantity swapped (``dataclasses.replace``) and asserts
that the check with the right id fails. The check bodies live in ``hons_codegen.verify.checks``.
"""

from __future__ import annotations

import os
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field, replace

from hons_codegen.budget import BudgetExceeded, deadline
from hons_codegen.derive.derivation import Derivation, derive
from hons_codegen.derive.inputs import CallerSignals
from hons_codegen.derive.mapping import GenericForm, generic
from hons_codegen.spec.model import Spec

PASS, FAIL, HOLDS_ON, NOT_RUN, ERRATUM = "pass", "fail", "holds-only-on", "not-run", "erratum"
STATUSES = (PASS, FAIL, HOLDS_ON, NOT_RUN, ERRATUM)

# Which guarantee a check supports. The fixed-time claim needs everything the first one needs too.
CONSTRAINTS = "constraints"  # boundedness of all signals and x_i(t) inside its constraint set
SETTLING = "settling"  # only the fixed-time settling claim (T and the residual set)
PAPER = "paper"  # a printed formula that differs from what the tool checks and uses
GUARANTEE_TITLES = {
    CONSTRAINTS: "boundedness of all signals and constraint satisfaction",
    SETTLING: "the fixed-time settling claim only (T (76), residual set (75))",
    PAPER: "errata: printed formulas the tool does not use (information)",
}

EXACT = "exact symbolic"
INTERVAL = "interval (rigorous numeric)"
NUMERIC = "numeric"


def _default_render(spec: Spec) -> dict[str, str]:
    from hons_codegen.codegen.emit import render

    return dict(render(spec).files)


@dataclass(frozen=True)
class Subject:
    """Everything a check may look at. Swap one field to mutate what a check sees."""

    spec: Spec
    derivation: Derivation
    forms: Callable[[str], GenericForm] = generic  # kind -> xi, mu (33), nu (34)
    render: Callable[[Spec], dict[str, str]] = _default_render  # file name -> text
    samples: int = 24  # sample points per numeric cross-check
    seed: int = 20230328
    caller: CallerSignals | None = None  # generate --caller-signals: what the controller reads from the caller
    # what one run of the checks shares (run_all makes a fresh one per run): work a check's ``prepare``
    # started before the first check (the C build), so no two runs, and no mutated Subject, share it
    work: dict | None = field(default=None, compare=False, repr=False)

    @staticmethod
    def of(spec: Spec, **kw) -> Subject:
        return Subject(spec, derive(spec), **kw)


@dataclass(frozen=True)
class Outcome:
    """One instance of a check, as the check function reports it."""

    status: str
    detail: str
    kind: str  # EXACT, INTERVAL, NUMERIC or a combination "exact symbolic + numeric"
    method: str  # how: the domain, the sampling or optimisation, the proof route
    instance: str = ""
    worst: str | None = None  # numeric: the worst value found and where
    holds_on: str | None = None  # HOLDS_ON: the set on which it holds
    eq: str | None = None  # overrides the registered equation for this instance


@dataclass(frozen=True)
class Result:
    id: str
    instance: str
    eq: str
    title: str
    guarantee: str
    status: str
    kind: str
    method: str
    detail: str
    worst: str | None
    holds_on: str | None
    seconds: float
    budget_exceeded: bool = False  # NOT_RUN because the check ran out of its wall-clock budget

    @property
    def name(self) -> str:
        return f"{self.id}[{self.instance}]" if self.instance else self.id

    def as_dict(self) -> dict:
        return {"id": self.id, "instance": self.instance, "name": self.name, "eq": self.eq, "title": self.title,
                "guarantee": self.guarantee, "status": self.status, "method_kind": self.kind,
                "method": self.method, "detail": self.detail, "worst": self.worst, "holds_on": self.holds_on,
                "seconds": round(self.seconds, 4), "budget_exceeded": self.budget_exceeded}


CheckFn = Callable[[Subject], Iterable[Outcome]]


@dataclass(frozen=True)
class CheckDef:
    id: str
    eq: str
    title: str
    guarantee: str
    fn: CheckFn = field(repr=False)


REGISTRY: dict[str, CheckDef] = {}
PREPARE: dict[str, Callable[[Subject], None]] = {}  # check id -> work to start before the checks run


def check(id: str, eq: str, title: str, guarantee: str) -> Callable[[CheckFn], CheckFn]:
    """Register a check function under a stable id (mutation tests and CI reports use it)."""

    def deco(fn: CheckFn) -> CheckFn:
        if id in REGISTRY:
            raise ValueError(f"duplicate check id {id}")
        REGISTRY[id] = CheckDef(id, eq, title, guarantee, fn)
        return fn

    return deco


def prepares(id: str) -> Callable[[Callable[[Subject], None]], Callable[[Subject], None]]:
    """Register work for check ``id`` that run_all starts before the first check (in a thread: a
    compiler runs on the other core while the symbolic checks run); it leaves its result in
    ``subj.work``, which the check reads, and the check does the work itself when it is not there."""

    def deco(fn: Callable[[Subject], None]) -> Callable[[Subject], None]:
        PREPARE[id] = fn
        return fn

    return deco


def _render_once(render: Callable[[Spec], dict[str, str]]) -> Callable[[Spec], dict[str, str]]:
    """``render`` for one run of the checks: the files of a spec rendered once (the C and the Python
    checks read the same rendering), each caller given its own dict."""
    done: dict[int, tuple[Spec, dict[str, str]]] = {}
    lock = threading.Lock()

    def once(spec: Spec) -> dict[str, str]:
        with lock:
            hit = done.get(id(spec))
            if hit is None or hit[0] is not spec:
                hit = done[id(spec)] = (spec, render(spec))
            return dict(hit[1])

    return once


def all_checks() -> list[CheckDef]:
    from hons_codegen.verify.checks import register_all

    register_all()
    return list(REGISTRY.values())


# wall-clock seconds one check may take (``verify --budget``; env HONS_VERIFY_BUDGET)
DEFAULT_BUDGET = float(os.environ.get("HONS_VERIFY_BUDGET", "120"))
_GRACE = 2.0  # beyond the budget, for a check that stops at its next checkpoint


def _budget_outcome(budget: float) -> Outcome:
    return Outcome(NOT_RUN, f"not run: budget exceeded (the check took longer than its {budget:g} s wall-clock "
                   "budget and was stopped; raise it with --budget)", "-", "-")


def run_check(cd: CheckDef, subj: Subject, budget: float | None = None) -> Iterator[Result]:
    """Run one check; an exception inside it is a failure of that check, never a pass.

    The check runs in a worker thread under a wall-clock ``budget``: the long loops inside it stop
    at their next ``budget.checkpoint()``, and a check that does not return within the budget (plus
    a grace period) is abandoned; either way its result is NOT_RUN "budget exceeded", never a hang.
    """
    budget = DEFAULT_BUDGET if budget is None else budget
    t0 = time.perf_counter()
    box: dict[str, object] = {}
    cancel = threading.Event()

    def work() -> None:
        try:
            with deadline(budget, cancel):
                box["outcomes"] = list(cd.fn(subj))
        except BudgetExceeded:
            box["budget"] = True
        except Exception as exc:  # noqa: BLE001 - a broken check must show up as a failure
            box["error"] = traceback.format_exception_only(type(exc), exc)[-1].strip()

    worker = threading.Thread(target=work, name=f"verify {cd.id}", daemon=True)
    worker.start()
    worker.join(budget + _GRACE)
    over = False
    if worker.is_alive():
        cancel.set()  # it stops at its next checkpoint; its result is ignored
        outcomes, over = [_budget_outcome(budget)], True
    elif box.get("budget"):
        outcomes, over = [_budget_outcome(budget)], True
    elif "error" in box:
        outcomes = [Outcome(FAIL, f"the check raised an error: {box['error']}", "-", "-")]
    else:
        outcomes = list(box.get("outcomes") or [])  # type: ignore[arg-type]
        if not outcomes:
            outcomes = [Outcome(NOT_RUN, "no instance of this check applies to the spec", EXACT, "-")]
    dt = (time.perf_counter() - t0) / len(outcomes)
    for o in outcomes:
        if o.status not in STATUSES:
            raise ValueError(f"check {cd.id} reported unknown status {o.status!r}")
        yield Result(cd.id, o.instance, o.eq or cd.eq, cd.title, cd.guarantee, o.status, o.kind, o.method,
                     o.detail, o.worst, o.holds_on, dt, over)


def run_all(subj: Subject, only: Iterable[str] | None = None, budget: float | None = None,
            progress: Callable[[int, int, str], None] | None = None, early=None) -> list[Result]:
    """Every registered check (or those in ``only``), each under its wall-clock ``budget``;
    ``progress(k, total, id)`` is called before check k runs. ``early`` (``verify.reuse.Early``):
    results of checks run before on a Subject whose inputs to them equal this one's, taken instead
    of running those checks again (it decides whether they may be)."""
    wanted = set(only) if only is not None else None
    todo = [cd for cd in all_checks() if wanted is None or cd.id in wanted]
    order = {cd.id: k for k, cd in enumerate(todo)}
    reused = [r for r in (early.results_for(subj) or []) if r.id in order] if early is not None else []
    todo = [cd for cd in todo if cd.id not in {r.id for r in reused}]
    subj = replace(subj, render=_render_once(subj.render), work={})
    from hons_codegen.verify import parallel

    here, there = parallel.split(todo) if parallel.jobs(todo) == 2 else (todo, [])
    if not (here and there):
        out = _serial(todo, subj, budget, progress, len(todo))
        return sorted(reused + out, key=lambda r: order[r.id])
    wait = parallel.run_forked(there, subj, lambda cds, s: _serial(cds, s, budget, None, len(cds)))
    out = _serial(here, subj, budget, progress, len(todo))
    theirs = wait()
    if theirs is None:  # the other process did not answer in full: its share runs here
        theirs = _serial(there, subj, budget, None, len(there))
    if progress is not None:
        for k, cd in enumerate(there):
            progress(len(here) + k, len(todo), cd.id)
    return sorted(reused + out + theirs, key=lambda r: order[r.id])  # stable: a check's instances keep their order


def _serial(todo: list[CheckDef], subj: Subject, budget: float | None,
            progress: Callable[[int, int, str], None] | None, total: int) -> list[Result]:
    for cd in todo:
        if cd.id in PREPARE:
            PREPARE[cd.id](subj)
    out: list[Result] = []
    for k, cd in enumerate(todo):
        if progress is not None:
            progress(k, total, cd.id)
        out.extend(run_check(cd, subj, budget))
    return out
