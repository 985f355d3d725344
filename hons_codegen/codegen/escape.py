"""The one way spec text reaches generated code, per target: escaped so it cannot end a comment,
a string or a docstring, and cannot become code.

Spec text that lands in the output (the ``description``, the spec's file name) goes through
``c_comment`` (C block comments, and the ``#`` comments of the Makefile and CMake files, which the
C backend renders too) or ``py_docstring`` / ``py_string``; names that become identifiers go
through ``c_identifier`` / ``py_identifier``, which refuse rather than repair.
"""

from __future__ import annotations

import keyword
import re

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
C_RESERVED = frozenset({
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum", "extern",
    "float", "for", "goto", "if", "inline", "int", "long", "register", "restrict", "return", "short", "signed",
    "sizeof", "static", "struct", "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "_Bool",
    "_Complex", "_Imaginary", "main",
})
MAX_LINE = 300  # characters of one escaped comment line


def _visible(ch: str) -> str:
    """A printable ASCII character as itself; anything else (control, DEL, non-ASCII) as <U+XXXX>."""
    o = ord(ch)
    return ch if 32 <= o < 127 else f"<U+{o:04X}>"


def c_comment(text: str) -> str:
    """``text`` as one line that is safe inside ``/* ... */`` (and after ``#`` in make/cmake files):
    printable ASCII only, no ``*/`` or ``/*``, no trigraph (``??/`` is a backslash to C99), no trailing
    backslash (a line splice)."""
    text = str(text)
    if len(text) > MAX_LINE:
        text = text[: MAX_LINE - 3] + "..."
    out = "".join(_visible(c) for c in text)
    while "*/" in out or "/*" in out:
        out = out.replace("*/", "* /").replace("/*", "/ *")
    while "??" in out:
        out = out.replace("??", "? ?")
    if out.endswith("\\"):
        out += "."
    return out


def py_docstring(text: str) -> str:
    """``text`` as one line that is safe inside a triple-quoted docstring (plain or raw): ASCII only,
    every backslash and double quote escaped, control characters and non-ASCII as escape sequences."""
    text = str(text)
    if len(text) > MAX_LINE:
        text = text[: MAX_LINE - 3] + "..."
    out = []
    for ch in text:
        o = ord(ch)
        if ch == "\\":
            out.append("\\\\")
        elif ch == '"':
            out.append('\\"')
        elif 32 <= o < 127:
            out.append(ch)
        elif o < 0x100:
            out.append(f"\\x{o:02x}")
        elif o < 0x10000:
            out.append(f"\\u{o:04x}")
        else:
            out.append(f"\\U{o:08x}")
    return "".join(out)


def py_string(text: str) -> str:
    """A Python string literal (with its quotes) whose value is ``text``; ASCII source only."""
    return ascii(str(text))


def c_identifier(name: str) -> str:
    """``name`` if it is a usable C identifier (ASCII, not a keyword); else ValueError."""
    if not isinstance(name, str) or not _IDENT.match(name) or name in C_RESERVED or name.startswith("__"):
        raise ValueError(f"{name!r} is not usable as a C identifier")
    return name


def py_identifier(name: str) -> str:
    """``name`` if it is a usable Python identifier (ASCII, not a keyword); else ValueError."""
    if not isinstance(name, str) or not _IDENT.match(name) or keyword.iskeyword(name) or name.startswith("__"):
        raise ValueError(f"{name!r} is not usable as a Python identifier")
    return name
