"""The model size limit protects, and the user can raise it (--max-bytes, ACTGEN_MAX_BYTES)."""

from __future__ import annotations

import json
from itertools import pairwise
from pathlib import Path

import pytest

from actgen.cli import main
from actgen.errors import InputError
from actgen.loaders.limited import (
    MAX_MODEL_BYTES,
    InputLimitError,
    LimitSettingError,
    human_size,
    max_model_bytes,
    parse_size,
    read_limited,
)


def indented_sequential(path: Path, actions: int) -> int:
    """A sequential activity written as indented JSON (JSON is YAML): about 110 bytes a node at indent 1."""
    ids = ["start", *[f"a{i}" for i in range(actions)], "done"]
    nodes = [
        {"id": "start", "kind": "initial"},
        *[{"id": f"a{i}", "kind": "action", "op": "noop"} for i in range(actions)],
        {"id": "done", "kind": "final"},
    ]
    document = {
        "activity": "seq",
        "layer": "primitive",
        "nodes": nodes,
        "edges": [{"from": a, "to": b} for a, b in pairwise(ids)],
    }
    path.write_text(json.dumps(document, indent=1))
    return path.stat().st_size


def test_the_11_megabyte_model_is_refused_with_the_hint_and_accepted_with_a_raised_limit(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE", "off")
    model = tmp_path / "seq100k.yaml"
    size = indented_sequential(model, 100_000)
    assert 10e6 < size < 16 * 1024 * 1024
    assert main(["validate", str(model)]) == 2
    refused = capsys.readouterr().out
    assert f"{model}: model file is {size / 2**20:.1f} MiB; YAML model files are limited to 8.0 MiB" in refused
    assert "--max-bytes SIZE or ACTGEN_MAX_BYTES=SIZE" in refused
    # simulate, not validate: validate's code-generation preflight refuses 100,000 items on its own
    assert main(["simulate", str(model), "--json", "--max-bytes", "16M"]) == 0
    accepted = json.loads(capsys.readouterr().out)
    assert accepted["status"] == "completed" and accepted["steps"] == 100_002
    assert max_model_bytes() == MAX_MODEL_BYTES  # the option held for that command only


def test_the_environment_sets_the_limit_both_ways(tmp_path, capsys, monkeypatch):
    model = tmp_path / "small.yaml"
    indented_sequential(model, 20)  # about 3 KB
    monkeypatch.setenv("ACTGEN_MAX_BYTES", "1K")
    assert main(["validate", str(model)]) == 2
    assert "YAML model files are limited to 1.0 KiB" in capsys.readouterr().out
    assert main(["validate", str(model), "--max-bytes", "64k"]) == 0  # the option wins over the environment
    capsys.readouterr()
    monkeypatch.setenv("ACTGEN_MAX_BYTES", "lots")
    assert main(["validate", str(model)]) == 2
    assert "ACTGEN_MAX_BYTES: 'lots' is not a size" in capsys.readouterr().err


def test_a_raised_limit_also_raises_the_read_ceiling(tmp_path, monkeypatch):
    from actgen.loaders.limited import MAX_INPUT_BYTES, max_read_bytes

    assert max_read_bytes() == MAX_INPUT_BYTES
    monkeypatch.setenv("ACTGEN_MAX_BYTES", "100M")
    assert max_read_bytes() == 100 * 1024 * 1024


@pytest.mark.parametrize(
    ("text", "size"),
    [
        ("16M", 16 << 20),
        ("16MB", 16 << 20),
        ("16MiB", 16 << 20),
        ("1.5g", 3 << 29),
        ("500k", 500 << 10),
        ("1000", 1000),
    ],
)
def test_sizes_are_read_as_people_write_them(text, size):
    assert parse_size(text) == size


@pytest.mark.parametrize("text", ["", "M", "lots", "-1M", "0", "nan", "inf"])
def test_what_is_not_a_size_is_refused(text):
    with pytest.raises(LimitSettingError):
        parse_size(text)
    assert issubclass(LimitSettingError, InputError)


def test_a_bad_option_value_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["validate", str(tmp_path), "--max-bytes", "lots"])
    assert exit_.value.code == 2
    assert "--max-bytes: 'lots' is not a size" in capsys.readouterr().err


def test_sizes_are_shown_in_the_units_the_option_reads():
    assert [human_size(n) for n in (512, 1024, 8 << 20, 3 << 29)] == ["512 bytes", "1.0 KiB", "8.0 MiB", "1.5 GiB"]


@pytest.mark.parametrize("size", [0, 1, 4095, 65536, 65537, 300_001])
def test_a_file_is_read_whole_whatever_its_size(tmp_path, size):
    data = bytes(range(256)) * (size // 256) + b"x" * (size % 256)
    path = tmp_path / "model.yaml"
    path.write_bytes(data)
    assert read_limited(path) == data
    assert read_limited(path, limit=size) == data
    if size:
        with pytest.raises(InputLimitError):
            read_limited(path, limit=size - 1)


@pytest.mark.parametrize("reported", [0, 10, 99_999])
def test_a_file_larger_than_its_stat_said_is_read_whole_or_refused(tmp_path, monkeypatch, reported):
    """The first read asks for the size ``fstat`` gave (and a byte more): a file that grew after
    it is still read to its end, and still refused past the limit."""
    import os

    data = b"y" * 200_000
    path = tmp_path / "model.yaml"
    path.write_bytes(data)
    real = os.fstat

    def stale(fd):
        info = real(fd)
        return os.stat_result((*info[:6], reported, *info[7:]))

    monkeypatch.setattr(os, "fstat", stale)
    assert read_limited(path) == data
    with pytest.raises(InputLimitError, match="larger than the limit"):
        read_limited(path, limit=150_000)
