"""Loading a spec file: strict validation of raw YAML into one resolved ``Spec``.

Every problem is collected and reported at once as FILE:LINE: FIELD: message (exit code 2).
Conditions over time are proved by interval branch-and-bound (``spec.intervals``), not sampled.
Reading single fields, the bounds pieces and the fuzzy layout is ``spec.fields`` (``FieldReader``,
which ``_Resolver`` extends); here is the order of the whole resolution and the cross-field checks.
"""

from __future__ import annotations

import hashlib
import keyword
import os
import stat
from pathlib import Path
from typing import Any, Protocol

import sympy as sp

from hons_codegen import cache
from hons_codegen.budget import BudgetExceeded, deadline, hard_deadline
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.spec import limits
from hons_codegen.spec import yaml_source as yamlsource
from hons_codegen.spec.conditions import check_conditions
from hons_codegen.spec.deployment_section import resolve_deployment
from hons_codegen.spec.expressions import (
    RESERVED,
    ExpressionError,
    T,
    is_odd_rational,
    parse_ratio,
)
from hons_codegen.spec.fields import FieldReader
from hons_codegen.spec.model import Spec, State, window
from hons_codegen.spec.plant_domain import check_defined
from hons_codegen.spec.plant_proof import box_function, check_plant, plant_constants
from hons_codegen.spec.schema import C_KEYWORDS, NAME_RE, STATE_RE, RawSpec
from hons_codegen.spec.schema_pass import schema_pass
from hons_codegen.spec.simulation_section import resolve_simulation
from hons_codegen.spec.text_proof import check_text


class _Collector:
    def __init__(self, doc: yamlsource.Document) -> None:
        self.doc = doc
        self.errors: list[SpecError] = []

        self.blocking = 0  # problems that leave a value the later checks cannot read
        self.held: frozenset[tuple] = frozenset()  # fields read as a placeholder (schema_pass)

    def add(self, path: tuple, message: str, *, kept: bool = False) -> None:
        """``kept``: the value is still what the user wrote (an even p, a dropped unknown key), so
        the checks after this one still run and report their own problems in the same pass. A
        message about a held field (or a part of one) is not given: its schema message stands."""
        if any(path[:len(h)] == h for h in self.held):
            self.blocking += 1
            return
        self.errors.append(SpecError(self.doc.file, yamlsource.field_name(path), message, self.doc.line(path)))
        self.blocking += not kept

    def raise_if_held(self) -> None:
        """Stop before the checks that would judge a placeholder (the conditions, the law's)."""
        if self.held:
            raise SpecErrors(self.errors, (NOT_CHECKED,))

    def raise_if_blocking(self, notes: tuple[str, ...] = ()) -> None:
        if self.blocking:
            raise SpecErrors(self.errors, notes)

    def raise_if_any(self) -> None:
        if self.errors:
            raise SpecErrors(self.errors)


def load_spec(path: str | Path, real: str | None = None, *, finish: Finish) -> Spec:
    """Read, validate and resolve a spec file; raise SpecErrors (exit code 2) on any problem.
    ``real`` (``generate --real``) replaces codegen.real before the checks, so every condition is
    proven in the type the code will use. Callers load through ``derive.load.load_spec``, which
    gives ``finish``."""
    path = Path(path)
    file = str(path)
    if not file:
        raise SpecErrors([SpecError("SPEC", "", "the spec file name is empty")])
    return load_spec_bytes(file, read_spec_file(file), real, finish=finish)


def read_spec_file(file: str) -> bytes:
    """The bytes of a regular file, at most the limit + 1: a FIFO, a device or a socket is refused at
    once (opened without blocking, judged by fstat), never read or waited on."""
    try:
        fd = os.open(file, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise SpecErrors([SpecError(file, "", f"cannot read the spec file: {exc.strerror or exc}")]) from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = ("a named pipe (FIFO)" if stat.S_ISFIFO(mode) else "a folder" if stat.S_ISDIR(mode)
                    else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a socket"
                    if stat.S_ISSOCK(mode) else "not a regular file")
            raise SpecErrors([SpecError(file, "", f"the spec is {kind}; give a regular YAML file")])
        with os.fdopen(fd, "rb", closefd=False) as fh:
            return fh.read(MAX_SPEC_BYTES + 1)
    except OSError as exc:
        raise SpecErrors([SpecError(file, "", f"cannot read the spec file: {exc.strerror or exc}")]) from None
    finally:
        os.close(fd)


MAX_SPEC_BYTES = 1_000_000


def load_spec_bytes(file: str, raw_bytes: bytes, real: str | None = None, *, finish: Finish) -> Spec:
    """The same as ``load_spec`` for a spec's bytes already in memory (a Dask worker gets them so)."""
    if len(raw_bytes) > MAX_SPEC_BYTES:
        raise SpecErrors([SpecError(file, "", "the spec file is larger than 1 MB")])
    try:
        text = raw_bytes.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecErrors([SpecError(file, "", "the spec file is not UTF-8 text")]) from None
    if "\x00" in text:
        raise SpecErrors([SpecError(file, "", "the spec file holds NUL characters (not a text file)")])
    try:
        doc = yamlsource.load(file, text)
    except SpecError as exc:
        raise SpecErrors([exc]) from None
    return resolve(doc, hashlib.sha256(raw_bytes).hexdigest(), real, finish=finish)


def resolve(doc: yamlsource.Document, sha: str, real: str | None = None, *, finish: Finish) -> Spec:
    col = _Collector(doc)
    if not isinstance(doc.data, dict):
        col.add((), "expected a mapping of spec fields at the top level")
        col.raise_if_any()
    raw, problems, held = schema_pass(doc.data)
    for loc, msg in problems:
        col.add(loc, msg, kept=True)
    if raw is None:
        col.raise_if_any()
    col.held = held  # after the schema's own messages, which are about exactly these fields
    if real is not None and real != raw.codegen.real:
        raw = raw.model_copy(update={"codegen": raw.codegen.model_copy(update={"real": real})})
    resolver = _Resolver(col, raw, finish)
    try:  # one budget for the whole load: cooperative in the proofs, a hard timer around everything else
        budget = limits.LOAD_BUDGET
        with deadline(budget), hard_deadline(budget + HARD_GRACE):
            return resolver.run(doc.file, sha)
    except BudgetExceeded as exc:
        doing = str(exc) if str(exc) and "budget" not in str(exc) else resolver.phase
        raise SpecErrors([SpecError(doc.file, "", f"the spec loader's time budget ran out ({limits.LOAD_BUDGET:g} s; "
                                    f"HONS_LOAD_BUDGET) while {doing}; no field was found wrong, but "
                                    "the spec could not be checked in time: simplify its expressions (or raise "
                                    "HONS_LOAD_BUDGET)")]) from None


NOT_CHECKED = ("the conditions over the horizon and the checks of the law were not run: they need the "
               "values above; fix those and run again")


def _said(said: set[str], name: str) -> bool:
    """Whether a problem was already reported at the field ``name``, inside it or around it."""
    return any(f == name or f.startswith(name + ".") or name.startswith(f + ".") for f in said if f)


def _window(spec: Spec, path: tuple) -> tuple[float, float]:
    """Where an expression of t applies: its piece's window for a bound, else the whole horizon."""
    horizon = float(spec.horizon)
    if path[0] == "states":
        pieces = spec.states[path[1]].pieces
        k = path[3] if path[2] == "bounds" else 0
        w = window(pieces[k], horizon) if k < len(pieces) else []
        return w[0] if w else (1.0, 0.0)
    return (0.0, horizon)


HARD_GRACE = 5.0  # seconds past the budget before the hard timer interrupts non-cooperative work


class Finish(Protocol):
    """The last step of a load, given by the stage that derives the law (``derive.load``): the
    mapping resolved into the Spec and the checks that need the derivation, run inside this
    loader's budget with its collector (``loading.col``) and phase (``loading.phase``), so their
    problems are located and reported with the rest. ``spec`` itself imports nothing of ``derive``."""

    def __call__(self, spec: Spec, raw: RawSpec, loading: Any) -> Spec: ...


class _Resolver(FieldReader):
    def __init__(self, col: _Collector, raw: RawSpec, finish: Finish) -> None:
        self.col = col
        self.raw = raw
        self.finish = finish
        self.phase = "reading the fields"  # what the loader is doing, for a message when the budget runs out

    def run(self, file: str, sha: str) -> Spec:
        raw, col = self.raw, self.col
        if not NAME_RE.fullmatch(raw.name) or raw.name in C_KEYWORDS or keyword.iskeyword(raw.name):
            col.add(("name",), f"{raw.name!r} is not usable as a C and Python identifier prefix "
                    "(letters, digits, '_', starting with a letter, at most 40 characters, not a keyword)")
        horizon = self.positive(("horizon",), raw.horizon)
        if horizon is not None and horizon > 10**6:
            col.add(("horizon",), "horizon longer than 1e6 s")
        n = len(raw.states)
        if n < 1:  # how many at most is what the real type carries through the cascade (limits.check_cascade)
            col.add(("states",), "expected at least 1 state, got 0")
            col.raise_if_blocking()
        names = []
        for i, st in enumerate(raw.states):
            name = st.name if st.name is not None else f"x{i + 1}"
            if not STATE_RE.fullmatch(name) or name in RESERVED or keyword.iskeyword(name):
                col.add(("states", i, "name"), f"{name!r} is not a usable state name (an identifier, at most "
                        f"16 characters, not one of: {', '.join(sorted(RESERVED))})")
            elif name in names:
                col.add(("states", i, "name"), f"state name '{name}' is used twice")
            names.append(name)
        col.raise_if_blocking()
        symbols = {nm: sp.Symbol(nm, real=True) for nm in names}
        t_only = {"t": T}
        params = self.plant_params(raw, names)
        param_syms = {nm: sp.Symbol(nm, real=True) for nm in params}
        plant_vars = {"t": T, **symbols, **param_syms}

        states = []
        for i, st in enumerate(raw.states):
            try:
                p = parse_ratio(st.p)
                if p < 1 or not is_odd_rational(p):  # the value stays: the other checks read it as written
                    col.add(("states", i, "p"), f"expected an odd rational >= 1 (like 3 or '5/3'), got {p}",
                            kept=True)
            except ExpressionError as exc:
                col.add(("states", i, "p"), str(exc))
                p = sp.Integer(1)
            pieces = self.pieces(i, st, t_only)
            states.append(State(names[i], symbols[names[i]], p, pieces,
                                self.number(("states", i, "L_bar"), st.L_bar),
                                self.number(("states", i, "H_under"), st.H_under)))
        reference = self.expr(("reference",), raw.reference, t_only)

        d = raw.design
        per = {k: self.per_step(("design", k), getattr(d, k), n) for k in
               ("lambda1", "lambda2", "sigma", "gamma", "a", "epsilon", "delta", "theta0")}
        r2 = self.positive(("design", "r2"), d.r2)
        g_lower = self.positive(("design", "g_lower"), d.g_lower)
        fuzzy = self.fuzzy(d.fuzzy, n)

        pl = raw.plant
        for key, seq in (("f", pl.f), ("g", pl.g), ("x0", pl.x0)):
            if len(seq) != n:
                col.add(("plant", key), f"expected {n} entries (one per state), got {len(seq)}")
        f_params = tuple(self.expr(("plant", "f", j), e, plant_vars) for j, e in enumerate(pl.f))
        g_params = tuple(self.expr(("plant", "g", j), e, plant_vars) for j, e in enumerate(pl.g))
        nominal = {param_syms[nm]: v for nm, v in params.items()}
        plant_f = tuple(e.subs(nominal) for e in f_params)
        plant_g = tuple(e.subs(nominal) for e in g_params)
        x0 = tuple(self.number(("plant", "x0", j), v) for j, v in enumerate(pl.x0))
        cg = raw.codegen
        safe_u = self.number(("codegen", "safe_u"), cg.safe_u)
        theta_min = self.positive(("codegen", "theta_min"), cg.theta_min)
        an = raw.analysis
        analysis = {"r1": self.positive(("analysis", "r1"), an.r1), "eta": self.positive(("analysis", "eta"), an.eta),
                    "v": self.per_step(("analysis", "v"), an.v, n)}
        for key in ("r1", "eta"):
            if not analysis[key] < 1:
                col.add(("analysis", key), f"expected a number in (0, 1), got {getattr(an, key)}")
        col.raise_if_blocking((NOT_CHECKED,))  # every field was read: only the conditions are left

        spec = Spec(
            file=file, source_sha256=sha, name=raw.name, description=raw.description,
            horizon=horizon, reference=reference, states=tuple(states),
            lambda1=per["lambda1"], lambda2=per["lambda2"], sigma=per["sigma"], gamma=per["gamma"],
            a=per["a"], epsilon=per["epsilon"], delta=per["delta"], r2=r2, g_lower=g_lower,
            theta0=per["theta0"], fuzzy=fuzzy, plant_f=plant_f, plant_g=plant_g, x0=x0,
            real=cg.real, safe_u=safe_u, theta_min=theta_min, analysis=analysis,
            simulation=(simulation := resolve_simulation(raw.simulation, float(horizon), col.add)),
            plant_params=params, plant_f_params=f_params, plant_g_params=g_params,
            deployment=None if raw.deployment is None else resolve_deployment(
                raw.deployment, n, tuple(float(v) for v in x0), {k: float(v) for k, v in params.items()},
                float(horizon), simulation.expect.error_after, lambda path, v: self.expr(path, v, t_only), col.add),
            runtime_params=cg.runtime_params,
            caller_signals=self.caller_signals(cg.caller_signals, names),
            templates=self.templates(cg.templates, file),
            units=self.units(raw.units, names),
        )
        col.raise_if_held()
        self.phase = "proving the conditions over the horizon (bounds, y_d and their gaps)"
        proved_key = (cache.fingerprint(spec),)
        if cache.get("conditions", proved_key) is not True:  # proved before: this exact spec, these sources
            found: list[tuple] = []
            check_conditions(spec, lambda path, message: (found.append(path), col.add(path, message)))
            if not found:
                cache.put("conditions", proved_key, True)  # only a complete proof is kept, never a failure
        said = {e.field for e in col.errors}
        for path, message in getattr(self, "deferred", []):  # what the code could not evaluate, if not said yet
            name = yamlsource.field_name(path)
            if not _said(said, name):
                col.add(path, message)
        if not col.errors:  # the costliest proof, so last; a spec refused already is not made to wait for it
            self.phase = "proving that sympy's reading of each expression of t is the text as written"
            check_text([(path, text, form, _window(spec, path)) for path, text, form in getattr(self, "timed", [])],
                       spec.real, col.add)
        if not col.errors:
            rows = [(("plant", key, j), e if isinstance(e, str) else repr(e))
                    for key, seq in (("f", pl.f), ("g", pl.g)) for j, e in enumerate(seq)]
            self.phase = "proving that the plant's f and g are defined and finite over the state box"
            check_defined(rows, box_function(spec), {st.name for st in spec.states} | {"t"},
                          plant_constants(spec), col.add)
            if not col.errors:
                self.phase = "proving that sympy's reading of the plant's f and g is the text as written"
                check_plant(spec, rows, plant_vars, col.add)
        spec = self.finish(spec, raw, self)  # the checks that need the law, by the stage that derives it
        col.raise_if_any()
        return spec

    def caller_signals(self, items: list[str] | None, states: list[str]) -> tuple[str, ...]:
        """codegen.caller_signals: 'reference' and/or state names (the same as generate --caller-signals)."""
        if items is None:
            return ()
        if not items:
            self.col.add(("codegen", "caller_signals"), "expected 'reference' and/or state names")
        for k, w in enumerate(items):
            if w != "reference" and w not in states:
                self.col.add(("codegen", "caller_signals", k),
                             f"'{w}' is neither 'reference' nor a state name ({', '.join(states)})")
        return tuple(dict.fromkeys(items))

    def units(self, units: dict[str, str], states: list[str]) -> dict[str, str]:
        """units: the unit of t, u and each state, as short printable text (axis labels of the plots)."""
        out = {}
        for key, text in units.items():
            if key not in ("t", "u", *states):
                self.col.add(("units", key), f"'{key}' is neither t, u nor a state name ({', '.join(states)})")
            elif not 0 < len(text) <= 24 or not text.isprintable():
                self.col.add(("units", key), f"expected a unit as 1 to 24 printable characters, got {text!r}")
            else:
                out[key] = text
        return out

    def plant_params(self, raw: RawSpec, states: list[str]) -> dict[str, sp.Rational]:
        """plant.params: identifiers that name neither a state nor a function or constant."""
        out: dict[str, sp.Rational] = {}
        for name, value in raw.plant.params.items():
            path = ("plant", "params", name)
            if not STATE_RE.fullmatch(name) or name in RESERVED or keyword.iskeyword(name) or name in C_KEYWORDS:
                self.col.add(path, f"{name!r} is not a usable parameter name (an identifier, at most 16 "
                             f"characters, not one of: {', '.join(sorted(RESERVED))})")
            elif name in states:
                self.col.add(path, f"'{name}' is also a state name")
            else:
                out[name] = self.number(path, value)
        return out
