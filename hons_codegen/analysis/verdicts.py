"""One verdict per mapping and state, shared by `mappings` (advice) and `compare` (what to run).

A state without bounds is not a question for any mapping: its xi is x whatever the mapping
(Remark 9), so it is reported as unconstrained and a mapping is never charged for it. A mapping
applies to a spec when it works on every constrained state; where an answer stays open
("unknown") the mapping is not refused, the open question is named.
"""

from __future__ import annotations

import dataclasses as dc

from hons_codegen.analysis import cases as cases_mod
from hons_codegen.derive.mappings import MAPPINGS, for_state
from hons_codegen.derive.mappings.questions import NA, NO, UNKNOWN, YES, analyse, works
from hons_codegen.spec.model import Spec, State

UNCONSTRAINED = "unconstrained: xi = x whatever the mapping (Remark 9); no mapping to choose"
PREFERENCE = ("umf",)  # after the spec's own choice, when it works: this paper's mapping, then the library's order


def constrained(st: State) -> bool:
    return any(pc.kind != "none" for pc in st.pieces)


def with_mapping(spec: Spec, name: str) -> Spec:
    """The spec with mapping ``name`` on every constrained state (unconstrained ones keep xi = x)."""
    return dc.replace(spec, states=tuple(dc.replace(st, mapping=name) if constrained(st) else st
                                         for st in spec.states))


def analyse_spec(spec: Spec, names: list[str]) -> dict:
    """mapping -> state -> {"verdict", "notes", "pieces": [answers per piece]}."""
    h = float(spec.horizon)
    out: dict = {}
    for name in names:
        per: dict = {}
        for i, st in enumerate(spec.states):
            if not constrained(st):
                per[st.name] = {"verdict": NA, "constrained": False, "note": UNCONSTRAINED, "notes": [], "pieces": []}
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
            per[st.name] = {"verdict": verdict, "constrained": True,
                            "constants": {k: str(v) for k, v in b.values}, "notes": notes,
                            "pieces": [{k: (v.as_dict() if hasattr(v, "as_dict") else v) for k, v in a.items()}
                                       for a in pieces]}
        out[name] = per
    return out


def spec_verdict(per_state: dict) -> tuple[bool, str]:
    """(applies, why) of one mapping on the spec: refused when it fails on a constrained state."""
    bad = [(s, r) for s, r in per_state.items() if r["verdict"] == NO]
    if bad:
        return False, "; ".join(f"{s}: {'; '.join(r['notes']) or 'fails'}" for s, r in bad)
    open_ = [(s, r) for s, r in per_state.items() if r["verdict"] == UNKNOWN]
    if open_:
        return True, "open: " + "; ".join(f"{s}: {'; '.join(r['notes'])}" for s, r in open_)
    return True, "works on every constrained state"


def _short(notes: list[str]) -> str:
    """The first failing question in a few words ("mu = 0 at t = 5, x = 0.8944"); the notes say more."""
    if not notes:
        return "fails"
    head = notes[0].split(" (")[0]
    return "does not apply" if head.startswith("does not apply") else head


def _choose(ok: list[str], current: str | None) -> str | None:
    for name in ((current,) if current else ()) + PREFERENCE + tuple(MAPPINGS):
        if name in ok:
            return name
    return None


def advice(spec: Spec, res: dict) -> dict:
    """Per constrained state the mapping to use and why, and one mapping for the whole spec."""
    names = list(res)
    states = []
    for st in spec.states:
        if not constrained(st):
            states.append({"state": st.name, "constrained": False, "use": "-", "why": UNCONSTRAINED})
            continue
        v = {nm: res[nm][st.name] for nm in names}
        ok = [nm for nm in names if v[nm]["verdict"] == YES]
        open_ = [nm for nm in names if v[nm]["verdict"] == UNKNOWN]
        use = _choose(ok, st.mapping)
        fails = [f"{nm} ({_short(v[nm]['notes'])})" for nm in names if v[nm]["verdict"] == NO]
        if use is None:
            why = ("no mapping of those checked works" + (f"; open: {', '.join(open_)}" if open_ else "")
                   + (f"; fail: {'; '.join(fails)}" if fails else ""))
        else:
            why = (f"{use} {MAPPINGS[use].eq} works (defined, mu > 0, monotone, barrier"
                   + (", alpha_0 finite" if st is spec.states[0] else "") + ")"
                   + ("; this paper's mapping" if use == "umf" else "")
                   + (f"; also work: {', '.join(n for n in ok if n != use)}" if len(ok) > 1 else "")
                   + (f"; fail: {'; '.join(fails)}" if fails else ""))
        states.append({"state": st.name, "constrained": True, "use": use or "none", "why": why,
                       "spec_uses": st.mapping, "works": ok, "open": open_,
                       "fails": [nm for nm in names if v[nm]["verdict"] == NO]})
    cons = [a for a in states if a["constrained"]]
    whole = [nm for nm in names if all(nm in a["works"] for a in cons)]
    current = {a["spec_uses"] for a in cons}
    use = _choose(whole, next(iter(current)) if len(current) == 1 else None)
    if not cons:
        spec_adv = {"use": "-", "why": "no state has bounds: xi = x for every state, the mapping does not matter"}
    elif use is None:
        spec_adv = {"use": "per state", "why": "no single mapping of those checked works on every constrained "
                    "state; set `mapping:` per state as advised above"}
    else:
        now = ", ".join(sorted(current))
        spec_adv = {"use": use, "why": f"{use} {MAPPINGS[use].eq} works on every constrained state "
                    f"({', '.join(a['state'] for a in cons)}); the spec uses {now}"
                    + ("" if current == {use} else f": set `mapping: {use}`")}
    return {"states": states, "spec": spec_adv}
