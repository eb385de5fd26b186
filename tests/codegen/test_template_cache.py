"""Compiled templates kept in the user cache (``codegen.templatecache``): a later process renders
from the entry without compiling; an edited template, a damaged entry or one that others may
write is compiled again; with the cache off nothing is written."""

from __future__ import annotations

import os

import jinja2
import pytest

from actgen.codegen import templatecache
from actgen.codegen.templatecache import TemplateCache


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("ACTGEN_CACHE", raising=False)
    templates = tmp_path / "templates"
    templates.mkdir()
    (templates / "t.j2").write_text("{% for i in items %}{{ i }};{% endfor %}")
    return templates


def render(templates, cache: TemplateCache) -> str:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates)), bytecode_cache=cache)
    return env.get_template("t.j2").render(items=[1, 2])


def entries(tmp_path) -> list:
    return sorted((tmp_path / "cache" / templatecache.FOLDER).rglob("*.code"))


def compiles(monkeypatch) -> list:
    """The templates jinja compiles from source from now on."""
    seen: list = []
    original = jinja2.Environment._compile

    def counted(self, source, filename):
        seen.append(filename)
        return original(self, source, filename)

    monkeypatch.setattr(jinja2.Environment, "_compile", counted)
    return seen


def test_a_new_process_renders_from_the_entry_without_compiling(folder, tmp_path, monkeypatch):
    assert render(folder, TemplateCache()) == "1;2;"
    assert len(entries(tmp_path)) == 1
    seen = compiles(monkeypatch)
    assert render(folder, TemplateCache()) == "1;2;"  # a fresh cache: what the next command has
    assert seen == []


def test_an_edited_template_is_compiled_again(folder, tmp_path, monkeypatch):
    render(folder, TemplateCache())
    (folder / "t.j2").write_text("{% for i in items %}[{{ i }}]{% endfor %}")
    seen = compiles(monkeypatch)
    assert render(folder, TemplateCache()) == "[1][2]"
    assert len(seen) == 1
    seen.clear()
    assert render(folder, TemplateCache()) == "[1][2]" and seen == []  # the entry was replaced


@pytest.mark.parametrize("spoil", ["damaged", "writable by others"])
def test_a_damaged_entry_or_one_others_may_write_is_not_run(folder, tmp_path, monkeypatch, spoil):
    render(folder, TemplateCache())
    (entry,) = entries(tmp_path)
    if spoil == "damaged":
        entry.write_bytes(entry.read_bytes()[:40])
    else:
        entry.chmod(0o666)
    seen = compiles(monkeypatch)
    assert render(folder, TemplateCache()) == "1;2;"
    assert len(seen) == 1


def test_with_the_cache_off_nothing_is_written(folder, tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE", "off")
    assert render(folder, TemplateCache()) == "1;2;"
    assert not (tmp_path / "cache").exists()
    assert os.listdir(folder) == ["t.j2"]
