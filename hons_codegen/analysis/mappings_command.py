"""``hons-codegen mappings SPEC``: every mapping of the library on every constrained state of SPEC,
and the table of cases 1-6 / unconstrained / switching on representative boundaries.

The questions and their methods are those of ``questions`` (docs/mappings.md); this module runs
them, prints a table and writes JSON. Exit 0 (a report), 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys

from hons_codegen.analysis import cases as cases_mod
from hons_codegen.analysis.questions import NA, NO, UNKNOWN, YES, analyse, works
from hons_codegen.derive.mappings import MAPPINGS, for_state
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.spec.loader import load_spec
from hons_codegen.spec.model import Spec

COLUMNS = (("applies", "applies"), ("defined", "defined"), ("mu_vanishes", "mu=0?"), ("monotone", "monotone"),
           ("barrier", "barrier"), ("alpha0_finite", "alpha_0"), ("limit_x", "xi->x"))


def parse_names(args: argparse.Namespace, text: str | None) -> list[str]:
    if not text:
        return list(MAPPINGS)
    names = [s.strip() for s in text.split(",") if s.strip()]
    bad = [n for n in names if n not in MAPPINGS]
    if bad or not names:
        raise SpecErrors([SpecError(args.spec, "--mappings", f"unknown mapping {', '.join(bad) or '(none given)'}; "
                                    f"known: {', '.join(MAPPINGS)}")])
    return names


def analyse_spec(spec: Spec, names: list[str]) -> dict:
    """mapping -> state -> {"verdict", "pieces": [answers per piece]} for every constrained state."""
    h = float(spec.horizon)
    out: dict = {}
    for name in names:
        per: dict = {}
        for i, st in enumerate(spec.states):
            if all(pc.kind == "none" for pc in st.pieces):
                per[st.name] = {"verdict": NA, "note": "unconstrained state: xi = x whatever the mapping (Remark 9)",
                                "pieces": []}
                continue
            b = for_state(spec, i, name)
            pieces = []
            for k, pc in enumerate(st.pieces):
                where = st.name if len(st.pieces) == 1 else f"{st.name}, piece {k + 1}"
                pieces.append(analyse(b, pc, h, spec.reference if i == 0 else None, where, spec.n))
            vs = [works(a) for a in pieces]
            verdict = NO if NO in vs else (UNKNOWN if UNKNOWN in vs else YES)
            notes = [cases_mod.summary(a) for a in pieces if works(a) != YES]
            if len(pieces) > 1 and pieces[0]["limit_x"].verdict != YES and any(
                    pc.kind == "none" for pc in st.pieces):
                verdict = NO
                notes.append("xi jumps where a piece without bounds switches to bounds from infinity")
            per[st.name] = {"verdict": verdict, "constants": {k: str(v) for k, v in b.values}, "notes": notes,
                            "pieces": [{k: (v.as_dict() if hasattr(v, "as_dict") else v) for k, v in a.items()}
                                       for a in pieces]}
        out[name] = per
    return out


def _merge(pieces: list[dict], key: str) -> str:
    """One verdict over the pieces: the bad one if any piece has it, else open, else the common one."""
    vals = [p[key]["verdict"] for p in pieces if key in p]
    if not vals:
        return "-"
    bad = YES if key == "mu_vanishes" else NO
    return bad if bad in vals else (UNKNOWN if UNKNOWN in vals else vals[0])


def print_report(spec: Spec, res: dict, table: list[dict] | None) -> None:
    print(f"mappings for {spec.file} (horizon {float(spec.horizon):g} s; methods: docs/mappings.md)")
    head = ["mapping", "state"] + [c[1] for c in COLUMNS] + ["verdict"]
    rows = []
    for name, per in res.items():
        for stn, r in per.items():
            rows.append([name, stn] + [_merge(r["pieces"], k) for k, _ in COLUMNS] + [
                {YES: "works", NO: "fails", UNKNOWN: "open", NA: "n/a"}[r["verdict"]]])
    _print_table(head, rows)
    notes = [(nm, stn, n) for nm, per in res.items() for stn, r in per.items() for n in r.get("notes", [])]
    if notes:
        print("what did not come out as the law needs (first failing question per piece):")
        for nm, stn, n in notes:
            print(f"  {nm} {MAPPINGS[nm].eq}, {stn}: {n}")
    if table is None:
        return
    print("\ncases 1-6, unconstrained, switching: the same questions on representative boundaries "
          "(cases.py); (+)/(-): the paper says the mapping applies / does not (Remarks 5-7, Sec. I)")
    by = {(r["case"], r["mapping"]): r for r in table}
    names = list(dict.fromkeys(r["mapping"] for r in table))
    rows = [[c.key, c.title] + [cases_mod.cell(by[(c.key, nm)]) for nm in names] for c in cases_mod.CASES]
    _print_table(["case", "boundaries"] + names, rows)
    dis = [r for r in table if r["agrees"] is False]
    print("disagreements with the paper's verdicts: " + ("none" if not dis else ""))
    for r in dis:
        print(f"  {r['mapping']} on case {r['case']}: paper says {r['claim']}; here {r['verdict']}: "
              f"{'; '.join(r['notes'])[:300]}")
    other = [r for r in table if r["agrees"] and r.get("reason_agrees") is False]
    print("same verdict, other reason: " + ("none" if not other else ""))
    for r in other:
        print(f"  {r['mapping']} on case {r['case']}: the paper's reason is {r['paper_reason']}; here "
              f"{', '.join(r['failing'])} fail(s) and {r['paper_reason']} does not")
    print("why each fails (first failing question):")
    for r in table:
        if r["verdict"] != YES and r["notes"]:
            print(f"  {r['mapping']} case {r['case']}: {r['notes'][0][:220]}")


def _print_table(head: list[str], rows: list[list[str]]) -> None:
    w = [max(len(str(x)) for x in col) for col in zip(head, *rows, strict=True)]
    for r in [head, ["-" * k for k in w], *rows]:
        print("  ".join(str(x).ljust(k) for x, k in zip(r, w, strict=True)).rstrip())


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    names = parse_names(args, getattr(args, "mappings", None))
    res = analyse_spec(spec, names)
    table = None if getattr(args, "no_cases", False) else cases_mod.table(names)
    doc = {"spec": str(args.spec), "name": spec.name, "horizon": float(spec.horizon), "mappings": res,
           "cases": table, "note": "proofs: interval branch-and-bound; otherwise located counterexamples or "
           "numeric evidence with its sampling (method of each answer); docs/mappings.md"}
    if args.json:
        try:
            with open(args.json, "w", encoding="utf-8") as fh:
                fh.write(json.dumps(doc, indent=2, default=str) + "\n")
        except OSError as exc:
            raise SpecErrors([SpecError(args.json, "--json", f"cannot write the report: {exc}")]) from None
    print_report(spec, res, table)
    sys.stdout.flush()
    return 0
