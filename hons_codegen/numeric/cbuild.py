"""The one C builder: find the compiler, build a shared object, an executable or an object file.

verify's implementation check, the C simulation engine and the tests all compile through
``build``, so the compiler, the flags and what counts as a clean build are decided here once.
No compiler found: ``find_cc`` returns None and the caller reports its check as not run.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

# The flag set the generated C must compile under without one diagnostic (the tests demand it).
STRICT = ("-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wshadow", "-Wconversion",
          "-Wdouble-promotion", "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wcast-qual")
# What verify and the simulation engine build with: the contract's language level, optimised.
DEFAULT = ("-std=c99", "-O2")
# What each kind of output adds to the command; only what is linked gets -lm.
KINDS = {"shared": ("-fPIC", "-shared"), "executable": (), "object": ("-c",)}


class BuildError(RuntimeError):
    """The compiler failed; ``command`` and ``diagnostics`` (its whole stderr) say how."""

    def __init__(self, command: Sequence[str], diagnostics: str) -> None:
        super().__init__(f"{shlex.join(command)} failed:\n{diagnostics.strip()[:2000]}")
        self.command = tuple(command)
        self.diagnostics = diagnostics


@dataclass(frozen=True)
class Built:
    """A successful build; ``diagnostics`` is what the compiler printed (empty when clean)."""

    path: Path
    command: tuple[str, ...]
    diagnostics: str

    @property
    def clean(self) -> bool:
        return not self.diagnostics.strip()


def find_cc() -> str | None:
    """$CC if it names a program (it may carry arguments, e.g. ``ccache gcc``), else cc, gcc or clang."""
    words = shlex.split(os.environ.get("CC", ""))
    if words and shutil.which(words[0]):
        return shlex.join([shutil.which(words[0]) or words[0], *words[1:]])
    for name in ("cc", "gcc", "clang"):
        path = shutil.which(name)
        if path:
            return path
    return None


def _argv(cc: str) -> list[str]:
    """The compiler as argv: a path to a program as it is, else split like a shell (find_cc's form)."""
    return [cc] if os.path.isfile(cc) else shlex.split(cc)


def build(cc: str, sources: Path | Sequence[Path], out: Path, *, kind: str = "shared",
          flags: Sequence[str] = DEFAULT, defines: Sequence[str] = (), timeout: float = 300) -> Built:
    """``cc FLAGS <kind's flags> -DDEFINES SOURCES -o OUT [-lm]``; BuildError if it fails."""
    srcs = [sources] if isinstance(sources, Path) else list(sources)
    cmd = [*_argv(cc), *flags, *KINDS[kind], *(f"-D{d}" for d in defines), *map(str, srcs), "-o", str(out)]
    if kind != "object":
        cmd.append("-lm")
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise BuildError(cmd, proc.stderr)
    return Built(out, tuple(cmd), proc.stderr)


def build_shared(cc: str, source: Path | Sequence[Path], out: Path, defines: Sequence[str] = (),
                 cached: bool = False) -> Path:
    """cc -std=c99 -O2 -shared of one or more generated sources (verify, simulate). ``cached``: a build
    of the very same inputs is taken from the derived-results cache (``cached_build``)."""
    if cached:
        return cached_build(cc, source, out, kind="shared", defines=defines).path
    return build(cc, source, out, kind="shared", defines=defines).path


def _toolchain(cc: str) -> list:
    """The compiler as the key sees it: each word, and for each that is a program its real path,
    size and modification time (an upgraded compiler is another key)."""
    out: list = []
    for word in _argv(cc):
        found = shutil.which(word) if not os.path.isabs(word) else word
        if found and os.path.isfile(found):
            st = os.stat(os.path.realpath(found))
            out.append([word, os.path.realpath(found), st.st_size, st.st_mtime_ns])
        else:
            out.append([word])
    return out


def _inputs_key(cc: str, srcs: list[Path], kind: str, flags: Sequence[str], defines: Sequence[str]) -> tuple:
    """Everything the object is a function of: the toolchain, the command's options, each source and
    every C file or header beside them (what a quoted #include can reach), by name and SHA-256."""
    files = sorted({p for s in srcs for p in s.parent.iterdir() if p.suffix in (".c", ".h") and p.is_file()}
                   | set(srcs))
    digests = [[p.name, hashlib.sha256(p.read_bytes()).hexdigest()] for p in files]
    return (_toolchain(cc), kind, list(flags), list(defines), [p.name for p in srcs], digests)


def cached_build(cc: str, sources: Path | Sequence[Path], out: Path, *, kind: str = "shared",
                 flags: Sequence[str] = DEFAULT, defines: Sequence[str] = ()) -> Built:
    """``build``, reusing an earlier build of exactly the same inputs (``_inputs_key``): the
    simulation engine builds the same C on every run of a spec (simulate, robust, each Dask worker,
    tune's every trial process), about a second of compiler time each. The object is kept in the
    cache folder with its SHA-256 in the entry; a missing or altered object is built again."""
    from hons_codegen import cache

    srcs = [sources] if isinstance(sources, Path) else list(sources)
    root = cache.folder()
    if root is None:
        return build(cc, srcs, out, kind=kind, flags=flags, defines=defines)
    key = _inputs_key(cc, srcs, kind, flags, defines)
    entry = cache.get("cbuild", key)
    if isinstance(entry, dict) and isinstance(entry.get("object"), str):
        stored = root / "objects" / entry["object"]
        try:
            data = stored.read_bytes()
        except OSError:
            data = None
        if data is not None and hashlib.sha256(data).hexdigest() == entry["object"].split(".")[0]:
            out.write_bytes(data)
            return Built(out, tuple(entry.get("command", ())), str(entry.get("diagnostics", "")))
    built = build(cc, srcs, out, kind=kind, flags=flags, defines=defines)
    data = out.read_bytes()
    name = f"{hashlib.sha256(data).hexdigest()}{out.suffix}"
    cache.write_atomic(root / "objects" / name, data)
    cache.put("cbuild", key, {"object": name, "command": list(built.command), "diagnostics": built.diagnostics})
    return built
