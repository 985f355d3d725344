"""What ``tune`` prints: the search, the checked designs, and what the chosen design traded
(the fixed-time bound T (76) before and after, the time at the actuator limit)."""

from __future__ import annotations

from typing import Any

from hons_codegen.reports import fmt, percent


def not_passed(rep: Any) -> list[str]:
    """The checks of verify's result object that failed or did not run, one line each."""
    from hons_codegen.verify.registry import FAIL, NOT_RUN

    marks = {FAIL: "FAIL", NOT_RUN: "SKIP"}
    return [f"{marks[r.status]} {r.name} {r.eq}: {r.detail}" for r in rep.results if r.status in marks][:20]


def settling_line(settling: dict) -> str:
    """T (76) and the least bound of the same inequality, of the source design and of the tuned one."""
    before, after = settling["before"], settling.get("after")

    def both(key: str) -> str:
        return f"{fmt(before[key])} s before" + (f", {fmt(after[key])} s after tuning" if after else "")

    return (f"  fixed-time bound T (76): {both('T_paper_76')}; least bound (Aldana-Lopez 2019): "
            f"{both('T_least_aldana_lopez_2019')}")


def _actuator(t: dict, u_max: float | None) -> str:
    text = f"max |u| {fmt(t['max_abs_u'])}"
    if u_max is not None:
        text += f", saturated {percent(t['saturated_fraction'])} of the time (u_max {fmt(u_max)})"
    return text


def print_summary(doc: dict) -> None:
    u_max = doc.get("u_max")
    print(f"{doc['name']}: tuned over {doc['budget']} trials x {doc['cases']} cases (seed {doc['seed']}, "
          f"{doc['workers']} worker(s), {doc['wall_s']:.3g} s); searched {', '.join(sorted(doc['searched']))}")
    b = doc["best_searched"]
    print(f"  best on the search cases: worst error {fmt(b['error_max'])}, {_actuator(b, u_max)}, "
          f"{b['violating_cases']} violating")
    for t in doc["validated"]:
        print(f"  checked on {doc['validate_cases']} fresh cases: trial {t['trial']}: "
              f"{t['violating_cases']} violating, worst error {fmt(t['error_max'])}, {_actuator(t, u_max)}")
    if doc["chosen"] is None:
        widened = f", and with the set scaled {doc['margin']:g}x too" if doc["margin"] > 1 else ""
        print("  no design met the constraints on every case (with at most "
              f"{percent(doc['max_saturation'])} of the time saturated{widened}): nothing written")
    else:
        reused = (doc.get("verify_reused") or {}).get("checks") or []
        print(f"  wrote {doc['written']}; verify exit {doc['verify_exit']}"
              + (f" ({len(reused)} design-independent checks taken from the source spec's run: same inputs)"
                 if reused else ""))
        jm = doc["joint_margins"].get(str(doc["chosen"]["trial"]))
        if doc["margin"] > 1:
            print(f"  margin: 0 violating with the set scaled {doc['margin']:g}x on the checked cases; joint margin "
                  f"on the search cases: " + (f"{jm['factor']:.3g}x ({jm['verdict']})" if jm else "not measured"))
        print("  design: " + ", ".join(f"{k} {fmt(v)}" for k, v in sorted(doc["chosen"]["values"].items())))
        print(f"  chosen: {_actuator(doc['chosen'], u_max)}")
    print(settling_line(doc["settling"]))
    if doc["front"]:
        print("  trade-off front (worst error vs max |u|): "
              + "; ".join(f"{fmt(t['error_max'])} @ {fmt(t['max_abs_u'])}" for t in doc["front"][:8]))
    for row in doc.get("dt_sweep", []):
        print(f"  dt {row['dt']:g} s: " + (f"best worst-case error {fmt(row['error_max'])}" if row["feasible"]
                                          else "no feasible design found"))
