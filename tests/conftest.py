from __future__ import annotations


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite generated/ from the current generator instead of diffing it")


def pytest_configure(config):
    """The on-disk cache of derived results (hons_codegen.cache) in a folder of this session, so the
    suite neither reads a developer's cache nor leaves entries in it (subprocesses inherit it)."""
    import os
    import tempfile

    if "HONS_CODEGEN_CACHE" not in os.environ:
        os.environ["HONS_CODEGEN_CACHE"] = config._hons_cache = tempfile.mkdtemp(prefix="hons-codegen-cache-")


def pytest_unconfigure(config):
    import shutil

    if getattr(config, "_hons_cache", None):
        shutil.rmtree(config._hons_cache, ignore_errors=True)
