"""``actgen generate --cell`` keeps the cell's facts in the user cache (``cli.generate``): a second
command with the same cell file does not import pydantic, and writes the same bytes; an edited,
invalid or damaged cell never comes from the cache; a cell naming a token is not kept. And what
the command before its workers fork no longer imports (issue 21 item 6): the executor for the
catalogue's rules, numpy for the cell's arm."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from codegen_paths import CELL, ROOT

from actgen.cell import load_cell
from actgen.codegen.generator import cell_facts, config_from_cell, config_from_facts

MODELS = ROOT / "activity_models"
# the command in a fresh interpreter; prints its exit code and the top-level modules it imported
PROBE = (
    "import sys, json\nfrom actgen.cli import main\ncode = main(sys.argv[1:])\n"
    "print('MODULES ' + json.dumps(sorted({m.split('.')[0] for m in sys.modules})), file=sys.stderr)\n"
    "sys.exit(code)\n"
)


def generate(cell: Path, out: Path, cache: Path | None, **env_extra: str) -> tuple[int, str, set[str]]:
    """(exit code, stderr, imported top-level modules) of ``actgen generate`` of the shipped models."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("ACTGEN_CACHE", "ACTGEN_ROBOT_TOKEN"))}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    env.update({"ACTGEN_CACHE_DIR": str(cache)} if cache else {"ACTGEN_CACHE": "off"})
    env.update(env_extra)
    argv = ["generate", str(MODELS), "--target", "all", "--cell", str(cell), "--out", str(out)]
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, env=env, cwd=ROOT, timeout=300
    )
    marker = [line for line in done.stderr.splitlines() if line.startswith("MODULES ")]
    assert marker, done.stderr[-2000:]
    return done.returncode, done.stderr, set(json.loads(marker[-1].removeprefix("MODULES ")))


def files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_a_second_generate_with_the_same_cell_skips_pydantic_and_writes_the_same_bytes(tmp_path):
    cache = tmp_path / "cache"
    code, _, cold = generate(CELL, tmp_path / "first", cache)
    assert code == 0 and "pydantic" in cold  # the first run validates the cell
    assert len(list((cache / "cell").glob("*.json"))) == 1
    code, _, warm = generate(CELL, tmp_path / "second", cache)
    assert code == 0 and "pydantic" not in warm
    assert files(tmp_path / "second") == files(tmp_path / "first") == files(ROOT / "generated")


def test_an_edited_cell_is_validated_again_and_its_new_facts_are_generated(tmp_path):
    cache = tmp_path / "cache"
    cell = tmp_path / "cell.yaml"
    text = CELL.read_text()
    cell.write_text(text)
    assert generate(cell, tmp_path / "first", cache)[0] == 0
    cell.write_text(text.replace("mass: 0.3 ", "mass: 0.4 "))  # the tool's mass, in the payload data
    code, _, modules = generate(cell, tmp_path / "second", cache)
    assert code == 0 and "pydantic" in modules
    table = json.loads((tmp_path / "second" / "skill_table.json").read_text())
    assert table["deployment"]["tool"]["mass"] == 0.4


def test_an_invalid_cell_is_refused_every_time(tmp_path):
    cache = tmp_path / "cache"
    cell = tmp_path / "cell.yaml"
    cell.write_text(CELL.read_text().replace("max_joint_speed: 1.5", "max_joint_speed: -1.5"))
    first = generate(cell, tmp_path / "first", cache)
    second = generate(cell, tmp_path / "second", cache)
    assert first[0] == second[0] == 2
    assert "max_joint_speed" in first[1] and first[1] == second[1]
    assert not (cache / "cell").exists() and not (tmp_path / "second").exists()


def test_a_cell_with_a_token_is_not_kept_and_the_environment_token_wins_on_a_hit(tmp_path):
    cache = tmp_path / "cache"
    cell = tmp_path / "cell.yaml"
    token = "123456-654321-111111-222222"
    cell.write_text(CELL.read_text().replace("port: 54600}", f"port: 54600, token: '{token}'}}"))
    assert generate(cell, tmp_path / "first", cache)[0] == 0
    assert token in (tmp_path / "first" / "python" / "task_controller.py").read_text()
    assert not (cache / "cell").exists()  # the token stays in the cell file only
    other = "777777-666666-555555-444444"
    assert generate(CELL, tmp_path / "plain", cache)[0] == 0  # kept: it names no token
    code, _, modules = generate(CELL, tmp_path / "env", cache, ACTGEN_ROBOT_TOKEN=other)
    assert code == 0 and "pydantic" not in modules
    assert other in (tmp_path / "env" / "python" / "task_controller.py").read_text()


def test_a_damaged_entry_is_ignored_and_the_cell_validated_afresh(tmp_path):
    cache = tmp_path / "cache"
    assert generate(CELL, tmp_path / "first", cache)[0] == 0
    (entry,) = (cache / "cell").glob("*.json")
    data = json.loads(entry.read_text())
    del data["facts"]["robot"]
    entry.write_text(json.dumps(data))
    code, _, modules = generate(CELL, tmp_path / "second", cache)
    assert code == 0 and "pydantic" in modules
    assert files(tmp_path / "second") == files(tmp_path / "first")


def test_the_facts_survive_json_as_the_config_the_cell_gives():
    cell = load_cell(CELL)
    direct = config_from_cell(cell)
    cached = config_from_facts(json.loads(json.dumps(cell_facts(cell))))
    assert vars(cached) == vars(direct)
    assert cached.limits == direct.limits and cached.tcp == direct.tcp
    assert isinstance(cached.home_joints, tuple) and isinstance(cached.limits.workspace_min, tuple)


def test_the_catalogue_the_cells_arm_and_the_protocol_import_neither_the_executor_nor_numpy_nor_lxml():
    code = (
        "import sys\nimport actgen.catalogue.constraints\nfrom actgen.geometry.armspec import ArmSpec\n"
        "from actgen.wire.units import float32_loss\nimport actgen.wire.protocol\n"
        "arm = ArmSpec.of('kuka_iiwa/model.urdf', 'lbr_iiwa_link_7', [0.0] * 7, [0, 0, 0.1], [1, 0, 0, 0])\n"
        "print('actgen.semantics.executor' in sys.modules, 'numpy' in sys.modules, 'lxml' in sys.modules, "
        "float32_loss(0.1) > 0)"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.split() == ["False", "False", "False", "True"]


def test_a_cell_that_is_a_fifo_is_refused_with_the_cache_on_and_nothing_is_kept(tmp_path):
    cell = tmp_path / "cell.yaml"
    os.mkfifo(cell)  # no writer: reading it as a plain file would block for ever
    cache = tmp_path / "cache"
    code, stderr, _ = generate(cell, tmp_path / "out", cache)
    assert code == 2 and "not a regular file" in stderr and "Traceback" not in stderr
    assert not (tmp_path / "out").exists() and not list(cache.glob("cell/*.json"))
