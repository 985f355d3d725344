"""The on-disk cache of derived results (hons_codegen.cache): a cached value equals a fresh
computation; a corrupt, stale or foreign entry is never used; the cache is really read (a planted
entry changes the answer, so these tests cannot pass with the cache silently unused)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from hons_codegen import cache

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "example1.yaml"


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    """An empty cache folder, and no in-process memo of the derivation-based checks."""
    from hons_codegen.derive import load

    folder = tmp_path / "cache"
    monkeypatch.setenv("HONS_CODEGEN_CACHE", str(folder))
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    return folder


def _counting(monkeypatch):
    """Count the fresh derivations of the name check and of the constants check."""
    from hons_codegen.derive import literals, names

    calls = {"names": 0, "constants": 0}
    collisions, constants = names.collisions, literals.constant_problems

    def count_names(spec, nms):
        calls["names"] += 1
        return collisions(spec, nms)

    def count_constants(spec):
        calls["constants"] += 1
        return constants(spec)

    monkeypatch.setattr(names, "collisions", count_names)
    monkeypatch.setattr(literals, "constant_problems", count_constants)
    return calls


def _names_key(spec):
    return (cache.fingerprint(spec), [st.name for st in spec.states] + list(spec.plant_params))


def _constants_key(spec):
    return (cache.fingerprint(spec),)


def _stored(folder: Path, namespace: str) -> list:
    """The values stored under ``namespace`` (read through the entries' own keys)."""
    out = []
    for f in sorted((folder / "derived").glob("*.json")):
        key = json.loads(json.loads(f.read_text())["key"])
        if key[1] == namespace:
            out.append(cache.get(namespace, tuple(key[2])))
    return out


def test_cached_equals_fresh(fresh_cache, monkeypatch):
    from hons_codegen.derive import load
    from hons_codegen.derive.literals import constant_problems
    from hons_codegen.derive.names import collisions, reserved_families

    calls = _counting(monkeypatch)
    spec = load.load_spec(EXAMPLE)
    assert calls == {"names": 1, "constants": 1}
    key = _names_key(spec)
    assert cache.get("names", key) == collisions(spec, key[1]) == {}
    assert cache.get("constants", _constants_key(spec)) == [list(p) for p in constant_problems(spec)]
    assert _stored(fresh_cache, "conditions") == [True]
    # a name the generator uses, asked fresh: the same families as the cached check would find
    assert "L_<k>" in reserved_families(spec) and collisions(spec, ["L_7"]) == {"L_7": "L_<k>"}
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    again = load.load_spec(EXAMPLE)
    assert calls == {"names": 1, "constants": 1}, "the second load derived again instead of reading the cache"
    assert again == spec


def test_a_planted_entry_is_read(fresh_cache, monkeypatch):
    """The cache is really consulted: an entry under the exact key changes the loader's answer."""
    from hons_codegen.derive import load
    from hons_codegen.errors import SpecErrors

    spec = load.load_spec(EXAMPLE)
    key = _names_key(spec)
    cache.put("names", key, {key[1][0]: "planted_<k>"})
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    with pytest.raises(SpecErrors) as err:
        load.load_spec(EXAMPLE)
    assert "planted_<k>" in str(err.value.problems if hasattr(err.value, "problems") else err.value)


def _entries(folder: Path) -> list[Path]:
    return sorted((folder / "derived").glob("*.json"))


@pytest.mark.parametrize("damage", ["garbage", "truncated", "value-edited", "empty", "wrong-type", "deep"])
def test_a_corrupt_entry_is_not_used(fresh_cache, monkeypatch, damage):
    from hons_codegen.derive import load

    spec = load.load_spec(EXAMPLE)
    files = _entries(fresh_cache)
    assert len(files) == 3  # names, constants, conditions
    for f in files:
        text = f.read_text()
        if damage == "garbage":
            f.write_bytes(os.urandom(200))
        elif damage == "truncated":
            f.write_text(text[: len(text) // 2])
        elif damage == "value-edited":  # a valid JSON entry whose value no longer matches its checksum
            entry = json.loads(text)
            entry["value"] = json.dumps({"x1": "L_<k>"}) if "names" in entry["key"] else json.dumps(False)
            f.write_text(json.dumps(entry))
        elif damage == "empty":
            f.write_text("")
        elif damage == "deep":  # nested past the parser's recursion limit
            f.write_text("[" * 200_000 + "]" * 200_000)
        else:
            f.write_text("[1, 2, 3]")
    assert cache.get("names", _names_key(spec)) is None
    assert cache.get("constants", _constants_key(spec)) is None
    assert len(_entries(fresh_cache)) == 3
    for f in _entries(fresh_cache):  # none of the damaged entries reads as a value
        with pytest.raises((ValueError, KeyError, TypeError, RecursionError)):
            entry = json.loads(f.read_text())
            if cache.hashlib.sha256(entry["value"].encode()).hexdigest() != entry["sha256"]:
                raise ValueError("checksum")
    calls = _counting(monkeypatch)
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    assert load.load_spec(EXAMPLE) == spec
    assert calls == {"names": 1, "constants": 1}


def test_a_stale_entry_is_not_used(fresh_cache, monkeypatch):
    """An entry of other sources (another code key), or one copied under another key's file name."""
    from hons_codegen.derive import load

    spec = load.load_spec(EXAMPLE)
    key = _names_key(spec)
    names = key[1]
    current = cache._path(fresh_cache, cache._key_text("names", key))
    assert cache.get("names", key) == {} and current.is_file()
    real_code_key = cache.code_key
    monkeypatch.setattr(cache, "code_key", lambda: "0" * 64)  # the tool's sources edited
    assert cache.get("names", key) is None
    cache.put("names", key, {names[0]: "stale_<k>"})
    stale = cache._path(fresh_cache, cache._key_text("names", key))
    monkeypatch.setattr(cache, "code_key", real_code_key)
    assert stale != current and cache.get("names", key) == {}
    current.write_bytes(stale.read_bytes())  # a stale entry under the current file name: its key differs
    assert cache.get("names", key) is None
    calls = _counting(monkeypatch)
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    assert load.load_spec(EXAMPLE) == spec and calls["names"] == 1


def test_another_spec_text_is_another_key(fresh_cache, tmp_path, monkeypatch):
    from hons_codegen.derive import load

    copy = tmp_path / "ex.yaml"
    copy.write_bytes(EXAMPLE.read_bytes())
    load.load_spec(copy)
    calls = _counting(monkeypatch)
    copy.write_text(EXAMPLE.read_text().replace("name: example1", "name: example1b", 1))
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    assert load.load_spec(copy).name == "example1b"
    assert calls == {"names": 1, "constants": 1}


def test_failed_conditions_are_not_kept(fresh_cache, tmp_path):
    from hons_codegen.derive import load
    from hons_codegen.errors import SpecErrors

    bad = tmp_path / "bad.yaml"
    text = EXAMPLE.read_text()
    assert "theta0" in text
    bad.write_text(text.replace("horizon: 20", "horizon: 20\n# edited"))
    load.load_spec(bad)  # a valid copy: its proofs are kept
    assert _stored(fresh_cache, "conditions") == [True]
    import re

    lower = re.search(r'lower: "([^"]*)"', text).group(0)
    bad.write_text(text.replace(lower, 'lower: "0.9"', 1))
    with pytest.raises(SpecErrors):
        load.load_spec(bad)
    kept = [json.loads(f.read_text())["key"] for f in _entries(fresh_cache)]
    assert sum('"conditions"' in k for k in kept) == 1  # only the valid copy's


def test_cache_off_and_unwritable(tmp_path, monkeypatch):
    from hons_codegen.derive import load

    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    monkeypatch.setenv("HONS_CODEGEN_CACHE", "off")
    assert cache.folder() is None and cache.jinja_cache(()) is None
    spec = load.load_spec(EXAMPLE)
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("HONS_CODEGEN_CACHE", str(blocker / "cache"))
    monkeypatch.setattr(load, "_DERIVED_CACHE", {})
    assert load.load_spec(EXAMPLE) == spec  # nothing can be written: computed, no error


def _render_files(spec):
    from hons_codegen.codegen.emit import render

    return render(spec).files


def test_compiled_templates_render_the_same(fresh_cache, monkeypatch):
    from hons_codegen.derive import load

    monkeypatch.setenv("HONS_CODEGEN_CACHE", "off")
    spec = load.load_spec(EXAMPLE)
    uncached = _render_files(spec)
    monkeypatch.setenv("HONS_CODEGEN_CACHE", str(fresh_cache))
    assert _render_files(spec) == uncached  # compiled and stored
    stored = sorted((fresh_cache / "jinja2").glob("*.j2c"))
    assert stored, "no compiled template was stored"
    assert _render_files(spec) == uncached  # read back
    for f in stored:  # corrupt each: compiled afresh, the same text
        f.write_bytes(f.read_bytes()[:40] + b"\x00garbage")
    assert _render_files(spec) == uncached
    for f in stored:
        f.write_bytes(b"")
    assert _render_files(spec) == uncached


def test_compiled_template_follows_an_edited_template(fresh_cache, tmp_path):
    """A user's template edited after it was compiled and cached renders as edited."""
    from hons_codegen import template_dirs

    (tmp_path / "c").mkdir()
    tpl = tmp_path / "c" / "x.j2"
    tpl.write_text("first {{ v }}\n")
    assert template_dirs.environment("c", tmp_path).get_template("x.j2").render(v=1) == "first 1\n"
    tpl.write_text("second {{ v }}\n")
    assert template_dirs.environment("c", tmp_path).get_template("x.j2").render(v=1) == "second 1\n"


def test_rendered_files_cached_equal_fresh(fresh_cache, monkeypatch):
    """The files read back equal a rendering with the cache off; a damaged entry is rendered afresh;
    a spec changed after loading is another key (its own files, not its file's)."""
    import dataclasses as dc

    import sympy as sp

    from hons_codegen.codegen import emit
    from hons_codegen.derive import load

    spec = load.load_spec(EXAMPLE)
    monkeypatch.setenv("HONS_CODEGEN_CACHE", "off")
    fresh = emit.render(spec, cached=True).files
    monkeypatch.setenv("HONS_CODEGEN_CACHE", str(fresh_cache))
    assert emit.render(spec).files == fresh and _stored(fresh_cache, "render") == []  # not asked: not kept
    assert emit.render(spec, cached=True).files == fresh
    entry, = _stored(fresh_cache, "render")
    assert dict(entry) == fresh and [n for n, _ in entry] == list(fresh)  # the files' order kept

    calls = []
    real_render = emit._render
    monkeypatch.setattr(emit, "_render", lambda *a: calls.append(1) or real_render(*a))
    read = emit.render(spec, cached=True).files
    assert read == fresh and list(read) == list(fresh) and calls == []  # read back, not rendered
    for f in _entries(fresh_cache):
        if '"render"' in json.loads(f.read_text())["key"]:
            f.write_text(f.read_text().replace("example1_control", "example1_kontrol"))
    assert emit.render(spec, cached=True).files == fresh and calls == [1]  # the checksum fails: rendered afresh

    other = dc.replace(spec, lambda1=(sp.Integer(16), sp.Integer(15)))  # same file, same bytes, another law
    monkeypatch.setenv("HONS_CODEGEN_CACHE", "off")
    other_fresh = emit.render(other, cached=True).files
    monkeypatch.setenv("HONS_CODEGEN_CACHE", str(fresh_cache))
    assert other_fresh != fresh and emit.render(other, cached=True).files == other_fresh


def test_the_folder_stays_bounded(fresh_cache, monkeypatch):
    """Past MAX_ENTRIES the least recently written entries go; the newest is kept and read."""
    monkeypatch.setattr(cache, "MAX_ENTRIES", 10)
    for k in range(25):
        cache.put("test", (k,), {"k": k})
        os.utime(cache._path(fresh_cache, cache._key_text("test", (k,))), (k, k))  # written in order k
    left = _entries(fresh_cache)
    assert 8 <= len(left) <= 10
    assert cache.get("test", (24,)) == {"k": 24} and cache.get("test", (0,)) is None
