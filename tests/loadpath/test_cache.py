"""Each model file is loaded once: a second command takes it from the cache, a changed file or a
damaged entry is loaded again, and what comes from the cache is what loading gives."""

from __future__ import annotations

import json
import shutil
import stat
from pathlib import Path

import pytest

from actgen.cli import main
from actgen.library import NON_MODEL_DIRS, Library
from actgen.loaders import cache

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def own_cache(tmp_path, monkeypatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(folder))
    cache.STATS.clear()
    return folder


@pytest.fixture
def models(tmp_path) -> Path:
    folder = tmp_path / "models"
    shutil.copytree(ROOT / "activity_models", folder, ignore=shutil.ignore_patterns(*NON_MODEL_DIRS))
    return folder


def _entries(folder: Path) -> list[Path]:
    return sorted(folder.rglob("*.json"))


def _debug_line(capsys) -> str:
    return next(line for line in capsys.readouterr().err.splitlines() if line.startswith("actgen: cache:"))


def test_a_second_run_takes_every_file_from_the_cache(own_cache, models, capsys):
    files = len(list(models.rglob("*.yaml")))
    assert main(["validate", str(models), "--debug"]) == 0
    # validate's own entry of its checks (cli/verdicts.py) counts too: made unless this process
    # has already imported the checking code (an earlier test), and then not read in this process
    checks = len(list((own_cache / "validate").glob("*.json")))
    assert _debug_line(capsys) == f"actgen: cache: {files + checks} miss, {files + checks} stored ({own_cache})"
    assert main(["validate", str(models), "--debug"]) == 0
    assert _debug_line(capsys) == f"actgen: cache: {files} hit ({own_cache})"


def test_a_changed_file_misses_and_the_others_hit(own_cache, models, capsys):
    files = len(list(models.rglob("*.yaml")))
    main(["validate", str(models)])
    io = models / "primitives" / "io.yaml"
    io.write_text(io.read_text() + "\n# changed\n")
    capsys.readouterr()
    assert main(["validate", str(models), "--debug"]) == 0
    assert _debug_line(capsys) == f"actgen: cache: {files - 1} hit, 1 miss, 1 stored ({own_cache})"


@pytest.mark.parametrize(
    "damage", [b"", b"{not json", b'{"key": "x"}', b"[1, 2, 3]", b"\x80\x81\x00", "same key, wrong shape"]
)
def test_a_damaged_entry_is_ignored_and_rebuilt(own_cache, models, damage):
    fresh = Library.load(models)
    entries = _entries(own_cache)
    assert entries
    for entry in entries:
        if damage == "same key, wrong shape":
            data = json.loads(entry.read_text())
            data["activities"] = [{"name": 1}]
            entry.write_text(json.dumps(data))
        else:
            entry.write_bytes(damage)
    cache.STATS.clear()
    again = Library.load(models)
    assert cache.STATS["corrupt"] == len(entries) and cache.STATS["hit"] == 0 and cache.STATS["stored"] == len(entries)
    assert again.activities == fresh.activities and again.diagnostics == fresh.diagnostics
    cache.STATS.clear()
    Library.load(models)
    assert cache.STATS["hit"] == len(entries)  # rebuilt entries are good again


@pytest.mark.parametrize("folder", ["activity_models", "tests/data/invalid", "tests/data"])
def test_what_comes_from_the_cache_is_what_loading_gives(own_cache, folder):
    fresh = Library.load(ROOT / folder)
    cache.STATS.clear()
    cached = Library.load(ROOT / folder)
    assert cache.STATS["hit"] > 0 and cache.STATS["miss"] == 0
    assert cached.activities == fresh.activities
    assert cached.diagnostics == fresh.diagnostics
    for name, activity in fresh.activities.items():
        other = cached.activities[name]
        assert [n.loc for n in other.nodes] == [n.loc for n in activity.nodes]
        assert [e.loc for e in other.edges] == [e.loc for e in activity.edges]


def test_entries_are_private_json(own_cache, models):
    Library.load(models)
    for entry in _entries(own_cache):
        assert stat.S_IMODE(entry.stat().st_mode) == 0o600
        assert json.loads(entry.read_bytes())["format"] == cache.FORMAT
    assert stat.S_IMODE(own_cache.stat().st_mode) == 0o700


def test_the_cache_can_be_switched_off(own_cache, models, monkeypatch, capsys):
    assert main(["validate", str(models), "--no-cache", "--debug"]) == 0
    assert _entries(own_cache) == [] and "actgen: cache: off" in capsys.readouterr().err
    monkeypatch.setenv("ACTGEN_CACHE", "off")
    Library.load(models)
    assert _entries(own_cache) == []


def test_an_unwritable_cache_never_fails_a_command(tmp_path, models, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(blocker / "cache"))
    cache.STATS.clear()
    library = Library.load(models)
    assert library.ok and cache.STATS["unstorable"] == len(list(models.rglob("*.yaml")))


def test_a_raised_size_limit_is_not_answered_by_a_cached_refusal(own_cache, tmp_path, monkeypatch):
    model = tmp_path / "m.yaml"
    model.write_text(
        "activity: m\nlayer: primitive\nnodes:\n  - {id: s, kind: initial}\n  - {id: f, kind: final}\nflow: [s, f]\n"
        + "# padding\n" * 200
    )
    monkeypatch.setenv("ACTGEN_MAX_BYTES", "1K")
    assert [d.code for d in Library.load(model).diagnostics] == ["file-too-large"]
    monkeypatch.setenv("ACTGEN_MAX_BYTES", "1M")
    assert Library.load(model).ok
