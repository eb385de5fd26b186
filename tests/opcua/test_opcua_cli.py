"""``actgen serve opcua`` refuses bad options with exit 2, a message and no traceback."""

from __future__ import annotations

import socket

import pytest
from opcua_helpers import MODELS, actgen

from actgen.errors import ModelError
from actgen.serve.opcua import OpcuaService, ServeOptions, server

pytestmark = pytest.mark.opcua


@pytest.mark.parametrize(
    "options, message",
    [
        (["--cell", "tcp://127.0.0.1:7000"], "give --robot-cell CELL.yaml"),
        (["--robot-cell", "cell.yaml"], "--robot-cell, --camera and --generated work only with --cell tcp://"),
        (["--cell", "nowhere.yaml"], "nowhere.yaml"),
        (["--cell", "robot"], "expected 'dry', a cell file"),
        (["--cert", "pki"], "--cert and --users go together"),
        (["--library", "no/such/models"], "no such file or directory"),
    ],
)
def test_bad_options_exit_2(options, message, tmp_path):
    done = actgen("serve", "opcua", "--library", str(MODELS), "--endpoint", "opc.tcp://127.0.0.1:1", *options)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr and "Traceback" not in done.stderr and "listening" not in done.stdout


def test_a_port_in_use_is_named(tmp_path, monkeypatch):
    opened = []
    monkeypatch.setattr(server, "open_cell", lambda *args: opened.append(args))  # the cell would be opened here
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        done = actgen("serve", "opcua", "--library", str(MODELS), "--endpoint", f"opc.tcp://127.0.0.1:{port}")
    assert done.returncode == 2 and f"opc.tcp://127.0.0.1:{port}: cannot listen there" in done.stderr, done.stderr
    assert opened == []  # refused before the cell (a pybullet world, a robot's link) was opened


def bad_recipe(tmp_path) -> str:
    recipe = tmp_path / "bad.json"
    recipe.write_text(
        '{"format": "actgen-recipe/1", "task": "t", "cell": "dry", "units": {"length": "mm", "orientation": '
        '"quaternion_wxyz"},'
        ' "skills": []}',
        encoding="utf-8",
    )
    return str(recipe)


def test_a_bad_recipe_file_is_refused_before_the_cell_opens(tmp_path):
    """With the other options, not after the cell (a pybullet world, a robot) and the server were up."""
    options = ServeOptions(
        library=str(MODELS), cell="dry", endpoint="opc.tcp://127.0.0.1:1", recipes=[bad_recipe(tmp_path)]
    )
    with pytest.raises(ModelError, match="bad.json"):
        OpcuaService(options)


def test_a_bad_recipe_file_is_refused_with_its_location(tmp_path):
    recipe = bad_recipe(tmp_path)
    done = actgen(
        "serve", "opcua", "--library", str(MODELS), "--endpoint", "opc.tcp://127.0.0.1:1", "--recipe", str(recipe)
    )
    assert done.returncode == 2 and str(recipe) in done.stderr and "Traceback" not in done.stderr, done.stderr
