"""The console entry point's quick exit (``cli.run``): the interpreter's teardown is skipped, while
the command's exit code, its whole output, the atexit handlers and other threads are kept."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

from tests.ctools import EXAMPLES

# a module-level object whose finaliser speaks only when the interpreter tears its modules down
_PROBE = textwrap.dedent("""
    import atexit, sys, threading, time
    class Teardown:
        def __del__(self):
            sys.__stderr__.write("torn down\\n")
    keep = Teardown()
    atexit.register(lambda: print("atexit ran", flush=True))
    def plugins():
        import pydantic.plugin._loader as loader
        print("plugins scanned" if loader._plugins is not None else "plugins not scanned", flush=True)
    atexit.register(plugins)
    if "thread" in sys.argv[1:2]:
        def late():
            time.sleep(0.3)
            print("thread finished", flush=True)
        threading.Thread(target=late).start()
    sys.argv = ["hons-codegen"] + sys.argv[2:]
    from hons_codegen.cli import run
    run()
""")


def _probe(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", _PROBE, *argv], capture_output=True, text=True, timeout=120)


def test_the_teardown_is_skipped_and_atexit_still_runs(tmp_path) -> None:
    done = _probe("-", "generate", str(EXAMPLES / "example1.yaml"), "-o", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    assert "atexit ran" in done.stdout
    assert "torn down" not in done.stderr
    assert (tmp_path / "out" / "example1_controller.c").stat().st_size > 0


def test_a_live_thread_gets_the_usual_exit() -> None:
    done = _probe("thread", "--version")
    assert done.returncode == 0, done.stderr
    assert "thread finished" in done.stdout and "atexit ran" in done.stdout
    assert "torn down" in done.stderr


def test_exit_codes_and_whole_output_survive(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: 3bad\n")
    done = subprocess.run([sys.executable, "-m", "hons_codegen", "generate", str(bad), "-o", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "error:" in done.stderr
    usage = subprocess.run([sys.executable, "-m", "hons_codegen", "no-such-command"], capture_output=True, text=True,
                           timeout=120)
    assert usage.returncode == 2 and "usage:" in usage.stderr
    # a long stdout through a pipe arrives whole: the mappings table, compared with the in-process call
    spec = str(EXAMPLES / "example1.yaml")
    piped = subprocess.run([sys.executable, "-m", "hons_codegen", "mappings", spec, "--json", "-"],
                           capture_output=True, text=True, timeout=300)
    assert piped.returncode == 0, piped.stderr
    inproc = subprocess.run([sys.executable, "-c", "import sys; from hons_codegen.cli import main; "
                             "sys.exit(main(['mappings', sys.argv[1], '--json', '-']))", spec],
                            capture_output=True, text=True, timeout=300)
    assert piped.stdout == inproc.stdout and len(piped.stdout) > 1000


def test_pydantic_plugins_are_not_looked_for_unless_asked(tmp_path) -> None:
    """The entry point leaves pydantic's plugin scan off by default; a caller's own setting wins."""
    import os

    args = ("-", "generate", str(EXAMPLES / "example1.yaml"), "-o", str(tmp_path / "out"))
    env = {k: v for k, v in os.environ.items() if k != "PYDANTIC_DISABLE_PLUGINS"}
    default = subprocess.run([sys.executable, "-c", _PROBE, *args], capture_output=True, text=True, timeout=120, env=env)
    assert default.returncode == 0, default.stderr
    assert "plugins not scanned" in default.stdout
    asked = subprocess.run([sys.executable, "-c", _PROBE, *args], capture_output=True, text=True, timeout=120,
                           env=env | {"PYDANTIC_DISABLE_PLUGINS": ""})
    assert asked.returncode == 0, asked.stderr
    assert "plugins scanned" in asked.stdout


# the collector's passes seen from inside a command run through the entry point, from the moment
# run() hands over to main(): each pass's count of frozen objects at its start (0: a pass over the
# start-up's objects), whether it was on when the spec file (the second argument) was read, and
# its state at exit
_GC_PROBE = textwrap.dedent("""
    import atexit, gc, json, sys
    import hons_codegen.cli as cli
    passes, started, at_read = [], [], []
    gc.callbacks.append(lambda phase, info: phase == "start" and started and passes.append(gc.get_freeze_count()))
    spec = sys.argv[2]
    def opened(event, args):  # the spec file's read: whether the collector was on by then
        if event == "open" and isinstance(args[0], str) and args[0] == spec:
            at_read.append(gc.isenabled())
    sys.addaudithook(opened)
    atexit.register(lambda: print(json.dumps({"passes": passes, "enabled": gc.isenabled(), "at_read": at_read,
                                              "frozen": gc.get_freeze_count()}), file=sys.__stderr__))
    main = cli.main
    def watched():
        started.append(True)
        return main()
    cli.main = watched
    sys.argv = ["hons-codegen"] + sys.argv[1:]
    cli.run()
""")


def _gc_seen(*argv: str, code: int = 0) -> dict:
    done = subprocess.run([sys.executable, "-c", _GC_PROBE, *argv], capture_output=True, text=True, timeout=300)
    assert done.returncode == code, done.stderr
    return json.loads(done.stderr.strip().splitlines()[-1])


def test_the_start_up_runs_without_the_collector_and_the_command_with_it(tmp_path) -> None:
    """No collector pass while the modules are imported; the collector on again, the start-up's
    objects frozen, before the spec file is read: for generate (whose imports come with its load)
    and for a command whose module is imported first (mappings)."""
    spec = str(EXAMPLES / "example1.yaml")
    for argv in (("generate", spec, "-o", str(tmp_path / "out")),
                 ("mappings", spec, "--mappings", "umf", "--json", str(tmp_path / "m.json"))):
        seen = _gc_seen(*argv)
        assert seen["enabled"], argv
        assert seen["frozen"] > 20000, (argv, seen["frozen"])  # sympy's and pydantic's modules and classes
        assert all(frozen > 0 for frozen in seen["passes"]), (argv, seen["passes"][:5])
        assert seen["at_read"] and all(seen["at_read"]), (argv, seen["at_read"])
    # a spec that does not load (exit 2): read with the collector on all the same
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: 3bad\n")
    seen = _gc_seen("generate", str(bad), "-o", str(tmp_path / "o"), code=2)
    assert seen["enabled"] and seen["at_read"] and all(seen["at_read"])


def test_main_in_process_leaves_the_callers_collector_alone(tmp_path) -> None:
    """``main`` (what tests and callers run in process) neither pauses nor freezes: only ``run`` does."""
    import gc

    from hons_codegen.cli import main

    frozen = gc.get_freeze_count()
    assert main(["generate", str(EXAMPLES / "example1.yaml"), "-o", str(tmp_path / "out")]) == 0
    assert gc.isenabled() and gc.get_freeze_count() == frozen
