"""A model file's loader is chosen by its suffix without making a Path per file
(``loaders._suffix``): the suffix must be exactly the one ``Path.suffix`` gives, or a file would be
loaded by the wrong reader or reported as of an unknown format."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from actgen.loaders import _suffix, load_file

NAMES = [
    "a/b.yaml", "b.YML", "a.b/c", "x.", ".hidden", "a/.yaml", "a/b.tar.gz", "b..yaml", "/x/y.uml", "foo",
    "dir.d/file", "..", "a/..", "a/b.", "m.mdxml", "a" + os.sep + "b.xmi",
]  # fmt: skip


@pytest.mark.parametrize("name", NAMES)
def test_the_suffix_is_the_one_path_gives(name):
    assert _suffix(name) == Path(name).suffix


def test_a_file_of_an_unknown_suffix_is_named_with_it(tmp_path):
    model = tmp_path / "model.yaml.txt"
    model.write_text("activity: a\nlayer: primitive\n")
    (found,) = load_file(model).diagnostics
    assert found.code == "unknown-format" and "'.txt'" in found.message and found.location.file == str(model)
