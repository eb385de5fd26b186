"""A grammar's LALR tables are built once and kept in the user cache as JSON
(``wire.lark_tables``): a later process loads them instead of building them, the loaded parser
parses exactly as one built from the grammar, and a damaged, foreign or stale entry is rebuilt."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import lark
import lark.lark
import pytest
from lark import Lark

from actgen.languages.krl import LANGUAGE as KRL
from actgen.languages.rapid import LANGUAGE as RAPID
from actgen.languages.urscript import LANGUAGE as URSCRIPT
from actgen.wire import lark_tables

ROOT = Path(__file__).resolve().parents[2]
PROGRAMS = {
    "krl": (KRL, "generated/krl/actgen_selector.src"),
    "rapid": (RAPID, "generated/rapid/actgen_selector.mod"),
    "urscript": (URSCRIPT, "generated/urscript/actgen_selector.script"),
}


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path))
    return tmp_path


@pytest.fixture(scope="module")
def krl_built(tmp_path_factory) -> Path:
    """A cache holding the KRL grammar's entry, built once: tests that need an entry to damage,
    mismatch or sit beside another copy it instead of building the grammar again (~0.5 s each)."""
    folder = tmp_path_factory.mktemp("krl-cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ACTGEN_CACHE_DIR", str(folder))
        lark_tables.parser(KRL.grammar_file)
    return folder


def with_krl_entry(cache: Path, krl_built: Path) -> None:
    shutil.copytree(krl_built / lark_tables.FOLDER, cache / lark_tables.FOLDER)


def entries(cache: Path) -> list[Path]:
    return sorted((cache / lark_tables.FOLDER).rglob("*.json"))


def no_grammar_building(monkeypatch) -> None:
    def refuse(*args, **kwargs):
        raise AssertionError("the grammar was built, not loaded from the cache")

    monkeypatch.setattr(lark.lark, "load_grammar", refuse)


@pytest.mark.parametrize("name", list(PROGRAMS))
def test_a_second_parser_is_loaded_from_the_entry_and_parses_as_lark_does(name, cache, monkeypatch):
    language, program = PROGRAMS[name]
    lark_tables.parser(language.grammar_file)
    [entry] = entries(cache)
    stored = json.loads(entry.read_text())  # JSON, never a pickle
    assert stored["format"] == lark_tables.FORMAT and entry.stem == stored["key"]
    fresh = Lark(language.grammar_file.read_text(), parser="lalr", maybe_placeholders=True, propagate_positions=True)
    no_grammar_building(monkeypatch)
    loaded = lark_tables.parser(language.grammar_file, propagate_positions=True)
    text = (ROOT / program).read_text() + "\n"
    ours, theirs = loaded.parse(text), fresh.parse(text)
    assert ours == theirs
    assert [t.meta.line for t in ours.iter_subtrees()] == [t.meta.line for t in theirs.iter_subtrees()]
    assert entries(cache) == [entry]


@pytest.mark.parametrize("damage", ["not json {", '{"key": "another", "format": 1, "tables": {}}', '{"key": 3}'])
def test_a_damaged_or_foreign_entry_is_ignored_and_rebuilt(damage, cache, monkeypatch, krl_built):
    with_krl_entry(cache, krl_built)
    [entry] = entries(cache)
    entry.write_text(damage if "another" not in damage else damage.replace("another", "0" * 40))
    parser = lark_tables.parser(KRL.grammar_file)
    assert parser.parse("DEF a()\nEND\n").data == "start"
    assert json.loads(entry.read_text())["key"] == entry.stem  # rewritten whole
    no_grammar_building(monkeypatch)
    lark_tables.parser(KRL.grammar_file)


def test_an_entry_whose_key_does_not_match_is_not_used(cache, monkeypatch, krl_built):
    with_krl_entry(cache, krl_built)
    [entry] = entries(cache)
    stored = json.loads(entry.read_text())
    stored["key"] = "0" * 40
    entry.write_text(json.dumps(stored))
    built = []
    real = lark.lark.load_grammar
    monkeypatch.setattr(lark.lark, "load_grammar", lambda *a, **k: built.append(1) or real(*a, **k))
    lark_tables.parser(KRL.grammar_file)
    assert built == [1] and json.loads(entry.read_text())["key"] == entry.stem


def test_an_edited_grammar_gets_its_own_entry(cache, tmp_path, krl_built, monkeypatch):
    edited = tmp_path / "grammar.lark"
    edited.write_text(KRL.grammar_file.read_text() + "\n// edited\n")
    with_krl_entry(cache, krl_built)
    [original] = entries(cache)
    lark_tables.parser(edited)
    assert len(entries(cache)) == 2 and original in entries(cache)
    no_grammar_building(monkeypatch)  # the original's entry is still the one it loads
    lark_tables.parser(KRL.grammar_file)
    assert len(entries(cache)) == 2


def test_with_the_cache_off_nothing_is_written(cache, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE", "off")
    assert lark_tables.parser(URSCRIPT.grammar_file).parse("def main():\nend\n").data == "start"
    assert entries(cache) == []


def test_the_key_covers_the_lark_version(monkeypatch):
    text = KRL.grammar_file.read_text()
    key = lark_tables._key(text)
    monkeypatch.setattr(lark, "__version__", "0.0.0")
    assert lark_tables._key(text) != key
