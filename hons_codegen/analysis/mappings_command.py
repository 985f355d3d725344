"""``hons-codegen mappings SPEC``: which mapping to use for each constrained state of SPEC and why,
then the evidence (every mapping of the library on every constrained state); with ``--cases`` also
the table of cases 1-6 / unconstrained / switching on representative boundaries (independent of SPEC).

The questions and their methods are those of ``questions`` (docs/mappings.md); the verdicts are
``verdicts``' (the ones `compare` uses). Exit 0 (a report), 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys

from hons_codegen.analysis import cases as cases_mod
from hons_codegen.analysis.verdicts import advice, analyse_spec
from hons_codegen.derive.load import load_spec
from hons_codegen.derive.mappings import MAPPINGS
from hons_codegen.derive.mappings.questions import NA, NO, UNKNOWN, YES
from hons_codegen.errors import SpecError, SpecErrors
from hons_codegen.reports import Report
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


def _merge(pieces: list[dict], key: str) -> str:
    """One verdict over the pieces: the bad one if any piece has it, else open, else the common one."""
    vals = [p[key]["verdict"] for p in pieces if key in p]
    if not vals:
        return "-"
    bad = YES if key == "mu_vanishes" else NO
    return bad if bad in vals else (UNKNOWN if UNKNOWN in vals else vals[0])


def print_report(spec: Spec, doc: dict) -> None:
    res, table = doc["mappings"], doc["cases"]
    print(f"mappings for {spec.file} (horizon {float(spec.horizon):g} s; methods: docs/mappings.md)")
    adv = doc["advice"]
    width = max(len(a["state"]) for a in adv["states"]) if adv["states"] else 4
    for a in adv["states"]:
        print(f"  {a['state']:{width}}  use {a['use']}: {a['why']}" if a["constrained"]
              else f"  {a['state']:{width}}  {a['why']}")
    print(f"  {'spec':{width}}  use {adv['spec']['use']}: {adv['spec']['why']}")
    print("\nthe evidence, per mapping and constrained state (docs/mappings.md):")
    head = ["mapping", "state"] + [c[1] for c in COLUMNS] + ["verdict"]
    rows = []
    for name, per in res.items():
        for stn, r in per.items():
            if not r.get("constrained", True):
                continue
            rows.append([name, stn] + [_merge(r["pieces"], k) for k, _ in COLUMNS] + [
                {YES: "works", NO: "fails", UNKNOWN: "open", NA: "n/a"}[r["verdict"]]])
    _print_table(head, rows)
    free = [stn for stn, r in next(iter(res.values()), {}).items() if not r.get("constrained", True)]
    if free:
        print(f"unconstrained (xi = x, no mapping to choose): {', '.join(free)}")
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


def build(spec: Spec, args: argparse.Namespace) -> dict:
    """The report: advice, the verdicts per mapping and state, and the case table when asked for."""
    names = parse_names(args, getattr(args, "mappings", None))
    res = analyse_spec(spec, names)
    table = cases_mod.table(names) if getattr(args, "cases", False) else None
    return {"spec": str(args.spec), "name": spec.name, "horizon": float(spec.horizon),
            "advice": advice(spec, res), "mappings": res, "cases": table,
            "note": "proofs: interval branch-and-bound; otherwise located counterexamples or numeric evidence "
            "with its sampling (method of each answer); docs/mappings.md"}


def run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    doc = build(spec, args)
    if not Report(doc).emit(args.json, args.spec):  # '-': the JSON alone on stdout
        print_report(spec, doc)
    sys.stdout.flush()
    return 0
