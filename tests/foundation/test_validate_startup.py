"""``actgen validate`` of one small file imports only what it needs (issue 21: < 120 ms wall).

No timing here (that is ``benchmarks/bench_startup.py``): each test runs the command in a fresh
interpreter and reads which modules it imported, which no machine load can change. The checks
after loading (verifier, catalogue, generator) import numpy, pydantic and jinja2; a second run of
the same models takes their result from the user cache (``actgen.cli.verdicts``), so the tests
also show that the cached result is the checked one, and that an edit checks afresh."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from actgen.cli import verdicts

ROOT = Path(__file__).resolve().parents[2]
SMALL = ROOT / "activity_models" / "primitives" / "io.yaml"
HEAVY = ("numpy", "networkx", "jinja2", "pydantic", "lark", "scipy", "pybullet", "OCP", "lxml")
NEVER = ("networkx", "pydantic", "scipy", "pybullet", "OCP", "lark")  # not even when the checks run
# what a cache hit never needs: hashlib (OpenSSL; _blake2 instead), shutil (argparse's width, with
# zlib, bz2, lzma), traceback (only --debug), threading (the SIGTERM handler), difflib (a typo hint)
UNUSED_ON_A_HIT = ("hashlib", "shutil", "bz2", "lzma", "traceback", "threading", "difflib", "yaml")
# the command in a fresh interpreter; prints its exit code and the top-level modules it imported
PROBE = (
    "import sys, json\nfrom actgen.cli import main\ncode = main(sys.argv[1:])\n"
    "print('MODULES ' + json.dumps(sorted({m.split('.')[0] for m in sys.modules})), file=sys.stderr)\n"
    "sys.exit(code)\n"
)
BAD_IO = """activities:
  - activity: wait_nope
    layer: primitive
    lanes: [robot]
    nodes:
      - {id: start, kind: initial, lane: robot}
      - {id: wait, kind: action, lane: robot, op: wait_input, args: {input: nope, value: true, timeout: 1.0}}
      - {id: done, kind: final, lane: robot}
    flow: [start, wait, done]
"""


def validate(*args: str, cache: Path | None) -> tuple[int, str, set[str]]:
    """(exit code, stdout, imported top-level modules) of ``actgen validate ARGS`` in a new process."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("ACTGEN_CACHE")}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    env.update({"ACTGEN_CACHE_DIR": str(cache)} if cache else {"ACTGEN_CACHE": "off"})
    done = subprocess.run(
        [sys.executable, "-c", PROBE, "validate", *args], capture_output=True, text=True, env=env, cwd=ROOT, timeout=120
    )
    marker = [line for line in done.stderr.splitlines() if line.startswith("MODULES ")]
    assert marker, done.stderr[-2000:]
    return done.returncode, done.stdout, set(json.loads(marker[-1].removeprefix("MODULES ")))


def test_a_second_validate_of_a_small_file_imports_no_heavy_module(tmp_path):
    code, first, cold = validate(str(SMALL), cache=tmp_path)
    assert code == 0 and "no problems found" in first
    assert "jinja2" in cold  # the first run checks: it renders every target without writing
    assert not cold & set(NEVER), sorted(cold & set(NEVER))
    code, second, warm = validate(str(SMALL), cache=tmp_path)
    assert (code, second) == (0, first)
    assert not warm & set(HEAVY), sorted(warm & set(HEAVY))
    assert not warm & set(UNUSED_ON_A_HIT), sorted(warm & set(UNUSED_ON_A_HIT))
    assert {"actgen", "json", "_blake2"} <= warm  # the probe sees what the command imported


def test_the_help_is_as_wide_as_argparse_makes_it(monkeypatch):
    """The CLI's formatter finds its width without shutil, as ``shutil.get_terminal_size`` does."""
    import argparse

    from actgen.cli import _Parser

    def help_of(parser_class: type) -> str:
        parser = parser_class(prog="actgen", description="a long description " * 12)
        parser.add_argument("--max-bytes", metavar="SIZE", help="the largest model file read " * 6)
        return parser.format_help()

    for columns in ("57", "0", "x", "200", None):
        if columns is None:
            monkeypatch.delenv("COLUMNS", raising=False)
        else:
            monkeypatch.setenv("COLUMNS", columns)
        assert help_of(_Parser) == help_of(argparse.ArgumentParser), columns
    assert help_of(_Parser).count("\n") > 10  # wrapped, not one line


def test_the_cached_checks_report_what_a_fresh_check_reports(tmp_path):
    model = tmp_path / "models" / "bad_io.yaml"
    model.parent.mkdir()
    model.write_text(BAD_IO)
    fresh = validate(str(model), "--json", cache=None)
    assert fresh[0] == 2
    found = {d["code"] for d in json.loads(fresh[1])["diagnostics"]}
    assert found, fresh[1]
    cache = tmp_path / "cache"
    assert validate(str(model), "--json", cache=cache)[:2] == fresh[:2]  # fills the cache
    code, out, modules = validate(str(model), "--json", cache=cache)
    assert (code, out) == fresh[:2]
    assert not modules & {"pydantic", "jinja2", "numpy"}  # the checks' result came from the cache
    assert list((cache / "validate").glob("*.json"))


def test_an_edited_model_is_checked_afresh(tmp_path):
    model = tmp_path / "io.yaml"
    model.write_text(SMALL.read_text())
    cache = tmp_path / "cache"
    assert validate(str(model), cache=cache)[0] == 0
    assert validate(str(model), cache=cache)[0] == 0
    model.write_text(BAD_IO)
    code, out, modules = validate(str(model), cache=cache)
    assert code == 2 and "names no digital input" in out
    assert "jinja2" in modules  # checked, not taken from the entry of the old text


def test_a_damaged_entry_is_ignored(tmp_path):
    model = tmp_path / "bad_io.yaml"
    model.write_text(BAD_IO)
    cache = tmp_path / "cache"
    expected = validate(str(model), cache=cache)[:2]
    entries = list((cache / "validate").glob("*.json"))
    assert entries
    for entry in entries:
        entry.write_text('{"key": "x", "format": 1, "diagnostics": []}')
    assert validate(str(model), cache=cache)[:2] == expected
    for entry in (cache / "validate").glob("*.json"):
        entry.write_text("{not json")
    assert validate(str(model), cache=cache)[:2] == expected


def test_the_code_fingerprint_sees_an_edit_behind_a_link(tmp_path):
    """Templates are a symbolic link inside the package: an edited template must miss."""
    package, outside = tmp_path / "package", tmp_path / "templates"
    package.mkdir()
    outside.mkdir()
    (package / "module.py").write_text("X = 1\n")
    (outside / "selector.j2").write_text("{{ a }}\n")
    (package / "templates").symlink_to(outside)
    before = verdicts.code_fingerprint(package)
    assert verdicts.code_fingerprint(package) == before
    (outside / "selector.j2").write_text("{{ a }} {{ b }}\n")
    assert verdicts.code_fingerprint(package) != before
    (package / "extra.py").write_text("")
    assert verdicts.code_fingerprint(package) != before


def test_a_process_that_loaded_the_checks_never_uses_an_entry(monkeypatch, tmp_path):
    """A program (or a test) that imported the checking code may have registered a language or
    patched a rule: it checks afresh."""
    import actgen.codegen  # noqa: F401  (imported: the condition under test)
    from actgen.library import Library

    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path))
    assert verdicts.key(Library.load([SMALL])) is None


def test_an_xmi_file_is_never_cached(monkeypatch, tmp_path):
    """An XMI model may read the modules it uses, which the key does not name: checked each time."""
    from actgen.library import Library

    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(verdicts, "CHECKERS", ())  # as in a fresh process: only the files decide
    assert verdicts.key(Library.load([SMALL])) is not None
    xmi = Library.load([ROOT / "tests" / "data" / "xmi" / "cameo19-lanes.xmi"])
    assert xmi.files
    assert verdicts.key(xmi) is None


def test_the_plain_cell_defaults_are_the_cell_models_defaults():
    """One set of numbers: a command without a cell checks against what a cell file without
    ``limits`` or ``tool`` would give."""
    from dataclasses import asdict

    from actgen.cell import IDENTITY, LimitsSpec
    from actgen.cell_defaults import DEFAULT_LIMITS, IDENTITY_POSE

    assert LimitsSpec().model_dump() == asdict(DEFAULT_LIMITS)
    assert IDENTITY.model_dump() == asdict(IDENTITY_POSE)


def test_an_install_misses_and_a_new_file_in_the_working_folder_does_not(monkeypatch, tmp_path):
    """A distribution installed into a site folder (a language plug-in, an updated jinja2) changes
    the folder's time; a file written into the working folder (generated code) must not."""
    package, site, work = tmp_path / "package", tmp_path / "lib" / "site-packages", tmp_path / "work"
    for folder in (package, site, work):
        folder.mkdir(parents=True)
    monkeypatch.setattr(sys, "path", [str(work), str(site)])
    before = verdicts.code_fingerprint(package)
    (work / "out.txt").write_text("generated\n")
    os.utime(work, ns=(1, 1))
    assert verdicts.code_fingerprint(package) == before
    (site / "plugin-1.0.dist-info").mkdir()
    os.utime(site, ns=(2, 2))
    assert verdicts.code_fingerprint(package) != before


def test_a_dry_run_does_not_import_the_recipe_cell_checks():
    """``recipe validate --cell`` samples motions on the cell's arm (kinematics, scipy): 0.35 s of
    imports that a run, and every recipe command without a cell, once paid in every process."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("ACTGEN_CACHE")}
    env.update(PYTHONPATH=os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")]), ACTGEN_CACHE="off")
    recipe = ROOT / "activity_models" / "recipes" / "assembly.json"
    done = subprocess.run(
        [sys.executable, "-c", PROBE, "run", str(recipe), "--cell", "dry"],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    marker = [line for line in done.stderr.splitlines() if line.startswith("MODULES ")]
    assert marker and "scipy" not in json.loads(marker[-1].removeprefix("MODULES "))


def test_the_command_runs_off_the_main_thread(capsys):
    """``main`` in a worker thread (a program embedding actgen) leaves SIGTERM alone and runs."""
    import signal
    import threading

    from actgen.cli import main

    before, codes = signal.getsignal(signal.SIGTERM), []
    worker = threading.Thread(target=lambda: codes.append(main(["validate", "--no-cache", str(SMALL)])))
    worker.start()
    worker.join(timeout=60)
    assert codes == [0] and "no problems found" in capsys.readouterr().out
    assert signal.getsignal(signal.SIGTERM) is before
