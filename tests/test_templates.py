"""generate --templates DIR: a user's template replaces the built-in one of its path, and nothing else.

The example (examples/templates/licence_header) wraps the built-in controller.h.j2 with a licence
header; the output must carry it, compile strictly, compute what the built-in controller computes
(a C driver compiled against each), be recorded in the manifest, and `--check` must see a change.
"""

from __future__ import annotations

import hashlib
import json
import subprocess

import pytest

from tests.ctools import EXAMPLES, ROOT
from tests.test_robust import cli

USER = ROOT / "examples" / "templates" / "licence_header"

DRIVER = r"""
#include "example1_controller.h"
#include <stdio.h>
int main(void)
{
    example1_state s;
    double x[2] = {0.1, -0.1}, u = 0.0;
    int k, rc = 0;
    example1_init(&s);
    for (k = 0; k < 50; ++k) {
        rc |= example1_step(&s, 0.001 * k, x, 0.001, &u);
        printf("%.17g\n", u);
        x[0] += 1e-4;
    }
    return rc;
}
"""


def _build_and_run(folder, tmp):
    (folder / "drv.c").write_text(DRIVER)
    exe = tmp / f"{folder.name}.bin"
    subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-o", str(exe),
                    str(folder / "drv.c"), str(folder / "example1_controller.c"), "-lm"], check=True,
                   capture_output=True, text=True)
    return subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout


def test_a_licence_header_template(tmp_path):
    own, ref = tmp_path / "own", tmp_path / "ref"
    rc, out, err = cli("generate", EXAMPLES / "example1.yaml", "-o", own, "--templates", USER)
    assert rc == 0, err
    rc, out, err = cli("generate", EXAMPLES / "example1.yaml", "-o", ref)
    assert rc == 0, err
    head = (own / "example1_controller.h").read_text()
    assert head.startswith("/*\n * Copyright (c) 2026 Example Robotics GmbH.") and "MISRA C:2012 deviation" in head
    assert head.endswith((ref / "example1_controller.h").read_text())  # the built-in header follows, whole
    for f in ("example1_controller.c", "example1_controller.py", "example1_sim.c"):
        assert (own / f).read_text() == (ref / f).read_text(), f
    assert _build_and_run(own, tmp_path) == _build_and_run(ref, tmp_path)
    man = json.loads((own / "example1_manifest.json").read_text())
    rec = man["templates"]["c/controller.h.j2"]
    assert rec == {"sha256": hashlib.sha256((USER / "c" / "controller.h.j2").read_bytes()).hexdigest(), "from": "user"}
    assert man["templates"]["c/controller.c.j2"]["from"] == "hons-codegen"
    assert man["templates"]["c/controller.c.j2"]["sha256"] == hashlib.sha256(
        (ROOT / "templates" / "c" / "controller.c.j2").read_bytes()).hexdigest()
    assert man["options"]["templates"] == str(USER)


def test_check_sees_a_changed_user_template(tmp_path):
    user = tmp_path / "tpl"
    (user / "c").mkdir(parents=True)
    (user / "c" / "controller.h.j2").write_text("/* v1 */\n{% include \"hons/controller.h.j2\" %}\n")
    out = tmp_path / "out"
    assert cli("generate", EXAMPLES / "example1.yaml", "-o", out, "--templates", user)[0] == 0
    rc, so, err = cli("generate", EXAMPLES / "example1.yaml", "-o", out, "--templates", user, "--check")
    assert rc == 0, so + err
    (user / "c" / "controller.h.j2").write_text("/* v2 */\n{% include \"hons/controller.h.j2\" %}\n")
    rc, so, err = cli("generate", EXAMPLES / "example1.yaml", "-o", out, "--templates", user, "--check")
    assert rc == 1 and "template c/controller.h.j2 (user) changed" in so + err, so + err
    # without the option the built-in templates are the reference: that differs too
    rc, so, err = cli("generate", EXAMPLES / "example1.yaml", "-o", out, "--check")
    assert rc == 1


@pytest.mark.parametrize("layout, expect", [
    ({"c/nonsense.j2": "x"}, "not a template this tool renders"),
    ({"controller.h.j2": "x"}, "not a template this tool renders"),
    ({"c/controller.h.j2": "{% if %}"}, "does not render"),
    ({"c/controller.h.j2": "{{ no_such_value }}"}, "does not render"),
])
def test_bad_user_templates_are_located(tmp_path, layout, expect):
    user = tmp_path / "tpl"
    for rel, text in layout.items():
        (user / rel).parent.mkdir(parents=True, exist_ok=True)
        (user / rel).write_text(text)
    rc, out, err = cli("generate", EXAMPLES / "example1.yaml", "-o", tmp_path / "out", "--templates", user)
    assert rc == 2 and expect in err and "--templates" in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()


def test_a_missing_template_folder_is_located(tmp_path):
    rc, out, err = cli("generate", EXAMPLES / "example1.yaml", "-o", tmp_path / "out", "--templates", tmp_path / "no")
    assert rc == 2 and "not a folder" in err


# ------------------------------------------------------------------ the spec key codegen.templates

def _spec_with_templates(tmp_path, folder: str):
    """example1 with ``codegen.templates: folder`` in tmp_path/spec/; the line of that key."""
    d = tmp_path / "spec"
    d.mkdir(exist_ok=True)
    text = (EXAMPLES / "example1.yaml").read_text()
    p = d / "s.yaml"
    p.write_text(text + f"codegen:\n  templates: {folder}\n")
    return p, len(text.splitlines()) + 2


def test_spec_key_names_the_folder_relative_to_the_spec(tmp_path, monkeypatch):
    """codegen.templates is read relative to the spec file (not the working folder), renders like
    --templates, is recorded as written in the manifest, and --check sees a template change."""
    import shutil

    shutil.copytree(USER, tmp_path / "spec" / "tpl")
    spec, _line = _spec_with_templates(tmp_path, "tpl")
    own, ref = tmp_path / "own", tmp_path / "ref"
    monkeypatch.chdir(tmp_path)  # the spec's folder is spec/, the key says tpl: spec/tpl
    rc, _out, err = cli("generate", spec, "-o", own)
    assert rc == 0, err
    rc, _out, err = cli("generate", spec, "-o", ref, "--templates", tmp_path / "spec" / "tpl")
    assert rc == 0, err
    assert "Example Robotics" in (own / "example1_controller.h").read_text()
    for f in ("example1_controller.h", "example1_controller.c", "example1_controller.py"):
        assert (own / f).read_text() == (ref / f).read_text(), f
    man = json.loads((own / "example1_manifest.json").read_text())
    assert man["options"]["templates"] == "tpl" and man["options"]["templates_from"] == "codegen.templates"
    want = hashlib.sha256((USER / "c" / "controller.h.j2").read_bytes()).hexdigest()
    assert man["templates"]["c/controller.h.j2"] == {"sha256": want, "from": "user"}
    monkeypatch.chdir(tmp_path / "spec")  # another working folder, the same output
    assert cli("generate", spec, "-o", own, "--check")[0] == 0
    tpl = tmp_path / "spec" / "tpl" / "c" / "controller.h.j2"
    tpl.write_text(tpl.read_text().replace("Example Robotics", "Other Robotics"))
    rc, out, _err = cli("generate", spec, "-o", own, "--check")
    assert rc == 1 and "c/controller.h.j2" in out


def test_cli_option_overrides_the_spec_key(tmp_path):
    """--templates wins over codegen.templates: the output is the built-in one when the option names a
    folder without templates, and the manifest records the option, not the key."""
    empty = tmp_path / "empty"
    (empty / "c").mkdir(parents=True)
    spec, _line = _spec_with_templates(tmp_path, str(USER))  # an absolute path is taken as it is
    rc, _out, err = cli("generate", spec, "-o", tmp_path / "a")
    assert rc == 0, err
    assert "Example Robotics" in (tmp_path / "a" / "example1_controller.h").read_text()
    rc, _out, err = cli("generate", spec, "-o", tmp_path / "b", "--templates", empty)
    assert rc == 0, err
    assert "Example Robotics" not in (tmp_path / "b" / "example1_controller.h").read_text()
    opts = json.loads((tmp_path / "b" / "example1_manifest.json").read_text())["options"]
    assert opts["templates"] == str(empty) and "templates_from" not in opts


@pytest.mark.parametrize("make, says", [
    (lambda d: None, "not a folder"),
    (lambda d: (d / "c").mkdir(parents=True) or (d / "c" / "nope.j2").write_text("x"), "c/nope.j2: not a template"),
])
def test_spec_key_errors_are_located(tmp_path, make, says):
    """A missing folder, or one with a file the tool does not render: exit 2 at the key's line, nothing written."""
    make(tmp_path / "spec" / "tpl")
    spec, line = _spec_with_templates(tmp_path, "tpl")
    rc, _out, err = cli("generate", spec, "-o", tmp_path / "out")
    assert rc == 2
    assert f"s.yaml:{line}: codegen.templates: " in err and says in err, err
    assert not (tmp_path / "out").exists()
