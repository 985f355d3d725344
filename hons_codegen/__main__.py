"""``python -m hons_codegen``: the same command line as ``hons-codegen``."""

from hons_codegen.cli import run

run()
