"""``hons-codegen-precommit check|verify [--generated DIR] SPEC...``: the pre-commit hooks of
.pre-commit-hooks.yaml (docs/pre-commit.md).

pre-commit passes the changed files; each YAML file that is a spec (it has ``states`` and
``design``) is checked: ``check`` runs ``generate --check SPEC -o DIR/<stem>`` (the folder layout
of this project: ``generated/<stem>/``), ``verify`` runs ``verify --quiet SPEC``. Other files are
skipped. Exit 0 when every spec passes, else the largest exit code of the commands.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path


def _is_spec(path: Path) -> bool:
    from hons_codegen.errors import SpecError
    from hons_codegen.spec import yaml_source

    try:
        data = yaml_source.load(str(path), path.read_text(encoding="utf-8")).data
    except (OSError, UnicodeDecodeError, SpecError):
        return path.suffix in (".yaml", ".yml")  # unreadable: let the command say why
    return isinstance(data, dict) and "states" in data and "design" in data


def main(argv: Sequence[str] | None = None) -> int:
    from hons_codegen.cli import main as cli

    p = argparse.ArgumentParser(prog="hons-codegen-precommit", description="the pre-commit hooks of hons-codegen")
    p.add_argument("hook", choices=["check", "verify"], help="check: generate --check; verify: verify --quiet")
    p.add_argument("--generated", metavar="DIR", default="generated",
                   help="the folder that holds one generated folder per spec, named by the spec's stem "
                   "(default: generated)")
    p.add_argument("files", nargs="*", metavar="FILE", help="the changed files pre-commit passes")
    args = p.parse_intermixed_args(argv)  # pre-commit puts the hook's args between the hook and the files
    code = 0
    for name in args.files:
        path = Path(name)
        if path.suffix not in (".yaml", ".yml") or not _is_spec(path):
            continue
        if args.hook == "check":
            rc = cli(["generate", name, "-o", str(Path(args.generated) / path.stem), "--check"])
        else:
            rc = cli(["verify", name, "--quiet"])
        code = max(code, rc)
    sys.stdout.flush()
    return code


if __name__ == "__main__":
    raise SystemExit(main())
