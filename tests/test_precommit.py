"""The pre-commit hooks (.pre-commit-hooks.yaml, hons_codegen/precommit.py): a clean generated folder
passes, an edited one fails naming the file, a YAML file that is no spec is skipped; and the hooks
run through pre-commit itself (`pre-commit try-repo`) in a temporary git repository."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from hons_codegen.cli import main as cli
from hons_codegen.precommit import main
from tests.ctools import EXAMPLES, ROOT


def _repo(tmp_path: Path) -> Path:
    repo = tmp_path / "repo"
    repo.mkdir()
    shutil.copy(EXAMPLES / "example1.yaml", repo / "example1.yaml")
    (repo / "other.yaml").write_text("just: data\n")
    assert cli(["generate", str(repo / "example1.yaml"), "-o", str(repo / "generated" / "example1")]) == 0
    return repo


def test_hook_entry_passes_clean_and_fails_edited(tmp_path, capsys, monkeypatch):
    repo = _repo(tmp_path)
    monkeypatch.chdir(repo)
    assert main(["check", "example1.yaml", "other.yaml", "README.md"]) == 0
    c = repo / "generated" / "example1" / "example1_controller.c"
    c.write_text(c.read_text().replace("15", "16", 1))
    capsys.readouterr()
    assert main(["check", "example1.yaml", "other.yaml"]) == 1
    assert "example1_controller.c" in capsys.readouterr().out
    assert main(["check", "--generated", "elsewhere", "example1.yaml"]) == 1  # no such folder: missing files


def test_hooks_file_names_the_entry_points():
    hooks = {h["id"]: h for h in yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())}
    assert set(hooks) == {"hons-codegen-check", "hons-codegen-verify"}
    assert all(h["language"] == "python" and h["entry"].startswith("hons-codegen-precommit ") for h in hooks.values())


def _git(repo: Path, *args: str) -> None:
    subprocess.run(["git", "-c", "user.email=t@example.org", "-c", "user.name=t", *args], cwd=repo, check=True,
                   capture_output=True)


def test_pre_commit_try_repo(tmp_path):
    """pre-commit installs this repository into its own environment and runs the check hook."""
    exe = shutil.which("pre-commit") or str(Path(sys.executable).with_name("pre-commit"))
    if not Path(exe).exists():
        pytest.fail("pre-commit is a test dependency (pip install -e '.[test]')")
    repo = _repo(tmp_path)
    _git(repo, "init", "-q")
    _git(repo, "add", "-A")
    _git(repo, "commit", "-qm", "init")
    env = {**os.environ, "PRE_COMMIT_HOME": str(Path.home() / ".cache" / "pre-commit-hons-tests")}
    run = lambda: subprocess.run([exe, "try-repo", str(ROOT), "hons-codegen-check", "--all-files"], cwd=repo,  # noqa: E731
                                 capture_output=True, text=True, env=env, timeout=1200)
    ok = run()
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert "hons-codegen generate --check" in ok.stdout and "Passed" in ok.stdout
    c = repo / "generated" / "example1" / "example1_controller.c"
    c.write_text(c.read_text().replace("15", "16", 1))
    bad = run()
    assert bad.returncode == 1 and "Failed" in bad.stdout and "example1_controller.c" in bad.stdout, bad.stdout
