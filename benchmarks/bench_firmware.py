"""Flash and stack of the float controller of every example on a Cortex-M4F.

Each example is generated with ``--real float`` and compiled as firmware would compile it:
arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -Os, with the strict
warnings, -Werror and -Wdouble-promotion. Reported per example:

- flash: .text and .rodata of NAME_controller.o (arm-none-eabi-size -A), and the growth of a
  minimal newlib-nano image (--gc-sections) once it calls NAME_step: the controller plus the
  single-precision libm functions it pulls in;
- stack: the deepest chain from NAME_step or NAME_control through the controller's own functions
  (-fstack-usage with -fcallgraph-info), without the frames of those library calls.

Run: .venv/bin/python benchmarks/bench_firmware.py   (needs gcc-arm-none-eabi and libnewlib-arm-none-eabi)
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hons_codegen.codegen.emit import generate  # noqa: E402
from hons_codegen.codegen.options import Options  # noqa: E402
from hons_codegen.derive.load import load_spec  # noqa: E402
from hons_codegen.numeric.cbuild import STRICT  # noqa: E402

CC = "arm-none-eabi-gcc"
CPU = ("-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard")
FLAGS = (*CPU, "-Os")
# what a double operation on this FPU turns into: a call of the soft-float double helpers
SOFT_DOUBLE = re.compile(r"__aeabi_d\w+|__aeabi_[fi]2d|__aeabi_d2\w+|\b(sin|cos|exp|exp2|pow|cbrt|sqrt|fabs|log)\b")

MAIN = r"""
#include "NAME_controller.h"
volatile NAME_real sink;
int main(void)
{
#if CALL
    NAME_state s;
    NAME_real x[NAME_N] = {0};
    NAME_real u;
    NAME_init(&s);
    (void)NAME_step(&s, 0.0f, x, 0.001f, &u);
    sink = u;
#else
    sink = 0.0f;
#endif
    return 0;
}
"""


@dataclass
class Firmware:
    name: str
    text: int  # bytes of .text in NAME_controller.o
    rodata: int
    linked: int  # growth of a minimal newlib-nano image when it calls NAME_step (controller + libm)
    stack: int  # bytes on the deepest chain through the controller's own functions
    chain: list[str]
    libm: list[str]  # library functions the controller calls
    diagnostics: str  # what the compiler printed (empty when clean)
    undefined: list[str]  # undefined symbols of the object


def _run(cmd: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=300)


def _sections(obj: Path, cwd: Path) -> dict[str, int]:
    out = _run(["arm-none-eabi-size", "-A", str(obj)], cwd).stdout
    sizes: dict[str, int] = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[1].isdigit():
            key = ".rodata" if parts[0].startswith(".rodata") else ".text" if parts[0].startswith(".text") else parts[0]
            sizes[key] = sizes.get(key, 0) + int(parts[1])
    return sizes


def _stack(ci: Path, name: str) -> tuple[int, list[str], list[str]]:
    """Deepest chain from NAME_step / NAME_control over the -fcallgraph-info graph (own frames only)."""
    text = ci.read_text()
    size, label = {}, {}
    for title, lab in re.findall(r'node: \{ title: "([^"]+)" label: "([^"]+)"', text):
        m = re.search(r"\\n(\d+) bytes", lab)
        label[title] = lab.split("\\n")[0]
        if m:
            size[title] = int(m.group(1))
    edges: dict[str, list[str]] = {}
    for src, dst in re.findall(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
        edges.setdefault(src, []).append(dst)
    libm = sorted({label[d] for ds in edges.values() for d in ds if d not in size and d in label})

    def deepest(node: str, seen: frozenset) -> tuple[int, list[str]]:
        best = (0, [])
        for nxt in edges.get(node, []):
            if nxt in size and nxt not in seen:
                best = max(best, deepest(nxt, seen | {nxt}), key=lambda b: b[0])
        return size[node] + best[0], [label[node], *best[1]]

    roots = [t for t in size if label[t] in (f"{name}_step", f"{name}_control")]
    worst = max((deepest(r, frozenset({r})) for r in roots), key=lambda b: b[0])
    return worst[0], worst[1], libm


def _linked(gen: Path, name: str, work: Path) -> int:
    sizes = []
    for call in (0, 1):
        (work / "main.c").write_text(MAIN.replace("NAME_N", f"{name.upper()}_N").replace("NAME", name))
        exe = work / f"img{call}.elf"
        proc = _run([CC, *FLAGS, "-std=c99", f"-DCALL={call}", "-ffunction-sections", "-fdata-sections",
                     "--specs=nano.specs", "--specs=nosys.specs", "-Wl,--gc-sections", f"-I{gen}", "main.c",
                     str(gen / f"{name}_controller.c"), "-lm", "-o", str(exe)], work)
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr)
        s = _sections(exe, work)
        sizes.append(s.get(".text", 0) + s.get(".rodata", 0))
    return sizes[1] - sizes[0]


def build(spec_path: Path, work: Path, extra: tuple[str, ...] = ()) -> Firmware:
    """Generate the float controller of ``spec_path`` into ``work`` and cross-compile it."""
    spec = load_spec(spec_path)
    opts = Options(real="float")
    gen = work / spec.name
    generate(spec, gen, opts)
    obj = gen / f"{spec.name}_controller.o"
    proc = _run([CC, *STRICT, *FLAGS, *extra, "-fstack-usage", "-fcallgraph-info=su", "-c",
                 f"{spec.name}_controller.c", "-o", obj.name], gen)
    if proc.returncode != 0:
        raise RuntimeError(f"{spec.name}: {proc.stderr}")
    sec = _sections(obj, gen)
    stack, chain, libm = _stack(gen / f"{spec.name}_controller.ci", spec.name)
    undefined = _run(["arm-none-eabi-nm", "-u", str(obj)], gen).stdout.split()[1::2]
    return Firmware(spec.name, sec.get(".text", 0), sec.get(".rodata", 0), _linked(gen, spec.name, gen), stack,
                    chain, libm, proc.stderr.strip(), undefined)


def main() -> None:
    if shutil.which(CC) is None:
        raise SystemExit(f"{CC} not found (apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi)")
    version = _run([CC, "--version"], ROOT).stdout.splitlines()[0]
    print(f"{version}; {' '.join(FLAGS)}; strict warnings, -Werror, -Wdouble-promotion; codegen.real = float\n")
    print("| example | .text | .rodata | image growth with libm | worst stack (own frames) | deepest chain |")
    print("|---|---|---|---|---|---|")
    libm: set[str] = set()
    with tempfile.TemporaryDirectory(prefix="bench-fw-") as tmp:
        for spec_path in sorted((ROOT / "examples").glob("*.yaml")):
            fw = build(spec_path, Path(tmp))
            libm |= set(fw.libm)
            print(f"| {fw.name} | {fw.text} B | {fw.rodata} B | {fw.linked} B | {fw.stack} B | "
                  f"{' > '.join(c.removeprefix(fw.name + '_') for c in fw.chain)} |")
    print(f"\nlibrary calls (their frames not counted): {', '.join(sorted(libm))}")


if __name__ == "__main__":
    main()
