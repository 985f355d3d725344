"""The Python controller's u-only body ``_law_u``: the same program as ``_law``, without the record.

``evaluate`` fills a ``Signals`` record (every intermediate signal, for inspection and tests);
a caller that only applies u pays for its construction and for every store into it. ``_law_u``
is ``_law`` line for line (the same statements in the same order, so the same floats) with the
record left out: a store of u or of dθ̂_i/dt becomes a local, every other store goes, and a failed
check returns None (``control`` then asks ``evaluate`` for the code, so the codes stay the C's).
"""

from __future__ import annotations

from hons_codegen.codegen.backends.python.statements import PyLang
from hons_codegen.codegen.printing import CodegenError
from hons_codegen.derive.program import BoundCheck, FuzzyCall, Program, SignalCheck
from hons_codegen.spec.model import Spec


def _local(field: str) -> str | None:
    """The local that keeps a stored signal ``_control`` returns (u, theta_dot[i]); None: dropped."""
    if field == "u":
        return "_u"
    if field.startswith("theta_dot[") and field.endswith("]"):
        return f"_td{int(field[len('theta_dot['):-1])}"
    return None


class ULang(PyLang):
    """PyLang's statements with the record left out (see the module docstring)."""

    def _store(self, field: str, value: str, ind: str) -> list[str]:
        local = _local(field)
        return [] if local is None or local == value else [f"{ind}{local} = {value}"]

    def fuzzy(self, f: FuzzyCall, depth: int) -> list[str]:
        return [ln for ln in super().fuzzy(f, depth) if not ln.lstrip().startswith("out.")]

    def signal_check(self, c: SignalCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        return [f"{ind}# {c.comment}", f"{ind}if not ({' and '.join(self.signal_conds(c))}):",
                f"{ind}    return None"]

    def bound_check(self, b: BoundCheck, depth: int) -> list[str]:
        ind = self.indent * depth
        conds, _ = self.bound_parts(b)
        return [f"{ind}if not ({' and '.join(conds)}):", f"{ind}    return None"]


def u_body(program: Program, spec: Spec) -> list[str]:
    """The lines of ``_law_u``: the blocks as ``_law`` has them, then the return of u and dθ̂/dt."""
    w = ULang(program, spec)
    body = [ln for b in program.blocks for ln in ([""] + w.lines_block(b, 1))]
    if any("out." in ln.split("#")[0] for ln in body):
        raise CodegenError("_law_u would store into the signals record")  # a statement kind ULang misses
    return body + [""] + _wrap("    return (", ["_u"] + [f"_td{i}" for i in range(spec.n)], ", ", ")", " " * 12)


def _wrap(head: str, parts: list[str], sep: str, tail: str, cont: str) -> list[str]:
    """``head + sep.join(parts) + tail`` in lines of at most about 100 columns, continued at ``cont``."""
    lines, cur = [], head
    for k, part in enumerate(parts):
        piece = part if k == 0 else sep + part
        if k and len(cur) + len(piece) + len(tail) > 100:
            lines.append(cur + sep.rstrip())
            cur, piece = cont, part
        cur += piece
    return lines + [cur + tail]


def fast_entry(n: int) -> list[str]:
    """The first test of ``_control`` and of ``evaluate``, unrolled for N: lists or tuples of N plain
    finite floats with every θ̂_i > 0 (the common case) pass with one type test per value, one sum
    and N comparisons; anything else goes to ``_plain`` (ints, numpy scalars and arrays), and what
    that refuses to ``evaluate``'s checks of the C."""
    xs, ths = [f"x{i}" for i in range(n)], [f"th{i}" for i in range(n)]
    one = "," if n == 1 else ""
    types = ["type(t) is float"] + [f"type({v}) is float" for v in xs + ths]
    ind, cont = " " * 8, " " * 16
    finite = _wrap(f"{cont}math.isfinite(", ["t"] + xs + ths, " + ", ") and", cont + " " * 14)
    test = (_wrap(f"{ind}if (", types, " and ", " and", cont) + finite
            + _wrap(cont, [f"{v} > 0.0" for v in ths], " and ", "):", cont))

    def unpack(names: list[str], src: str) -> list[str]:
        if len(names) <= 8:
            return [f"{ind}{', '.join(names)}{one} = {src}"]
        return _wrap(f"{ind}(", names, ", ", f") = {src}", ind + " ")

    parts = [*xs[:-1], f"{xs[-1]}{one})", f"({ths[0]}", *ths[1:]]
    parts[-1] += f"{one})"
    plain = _wrap(f"{ind}    plain = t, (", parts, ", ", "", ind + " " * 17)
    head = "    if type(x) in _SEQUENCES and type(theta) in _SEQUENCES and len(x) == N and len(theta) == N:"
    slow = "plain = _plain(theta, t, x)"
    return ([head] + unpack(xs, "x") + unpack(ths, "theta") + test + plain
            + [f"{ind}else:", f"{ind}    {slow}", "    else:", f"{ind}{slow}"])
