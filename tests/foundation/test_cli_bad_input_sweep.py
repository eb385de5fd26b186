"""Regressions from the bad-input sweep over every sub-command: exit 2, the file named, no traceback,
nothing written."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import background
from one_process import Ran, run_here

MODELS = Path(__file__).resolve().parents[2] / "activity_models"


def actgen(*args: object, cwd: Path | None = None) -> Ran:
    """In this process: what is asserted is the command's answer (exit code, message, files); the
    quick demo below runs in a process of its own (``python -m actgen``, its warnings)."""
    return run_here(*args, cwd=cwd)


def assert_bad_input(out: Ran, named: object) -> None:
    assert out.returncode == 2, out.stderr
    assert str(named) in out.stderr + out.stdout
    assert "Traceback" not in out.stderr and "internal error" not in out.stderr


def test_out_path_that_is_a_directory_names_it_and_leaves_no_temp_file(tmp_path: Path):
    target = tmp_path / "net.pnml"
    target.mkdir()
    out = actgen("export", MODELS, "--activity", "assembly", "--out", target)
    assert_bad_input(out, target)
    assert "is a folder; a file is needed here" in out.stderr
    assert list(tmp_path.iterdir()) == [target] and not any(target.iterdir())


def test_out_path_below_a_regular_file_is_bad_input(tmp_path: Path):
    blocker = tmp_path / "plain.txt"
    blocker.write_text("not a directory\n")
    out = actgen(
        "recipe", "make", MODELS / "sessions" / "assembly.yaml", "--library", MODELS, "--out", blocker / "r.json"
    )
    assert_bad_input(out, blocker)
    assert blocker.read_text() == "not a directory\n" and sorted(tmp_path.iterdir()) == [blocker]


def test_generate_into_a_path_below_a_file_is_bad_input(tmp_path: Path):
    blocker = tmp_path / "plain.txt"
    blocker.write_text("x\n")
    out = actgen("generate", MODELS, "--target", "python", "--out", blocker / "gen")
    assert_bad_input(out, blocker / "gen")
    assert sorted(tmp_path.iterdir()) == [blocker]


def test_simulate_without_activity_reports_the_broken_file_not_an_empty_choice(tmp_path: Path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("activity: [\n  bad")
    gantt = tmp_path / "g.svg"
    out = actgen("simulate", broken, "--gantt", gantt)
    assert_bad_input(out, f"{broken}:3: malformed YAML")
    assert "choose one with --activity" not in out.stderr
    assert not gantt.exists()


def test_cad_annotate_with_a_missing_task_file_fails_before_loading_any_library(tmp_path: Path):
    missing = tmp_path / "sub" / "no_task.yaml"
    written = tmp_path / "annotated.step"
    out = actgen("cad", "annotate", MODELS / "cad" / "assembly.step", "--task", missing, "--out", written)
    assert_bad_input(out, missing)
    assert "no such task file" in out.stderr
    assert not written.exists()


@background.job("quick_demo")
def _quick_demo(folder: Path) -> tuple[Path, subprocess.CompletedProcess]:
    """``python -m actgen demo --quick`` from a folder without activity_models (the demo's entry-point
    test: a fresh interpreter, so its warnings print as a user's would), in the background lane."""
    return folder, subprocess.run(
        [sys.executable, "-m", "actgen", "demo", "--quick", "--models", MODELS, "--out", folder / "demo"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=folder,
    )


@pytest.fixture(scope="module")
def quick_demo(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    return background.result("quick_demo", tmp_path_factory)


def test_quick_demo_runs_from_a_directory_without_activity_models(quick_demo):
    tmp_path, out = quick_demo
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr
    assert "demo complete" in out.stdout
    assert (tmp_path / "demo" / "run_virtual").is_dir()
    assert "warning" not in out.stdout + out.stderr and "deprecated" not in out.stderr  # a clean first run
    assert [line for line in out.stdout.splitlines() if line.strip().startswith("$")]
    assert all(line.strip().startswith("$ actgen ") for line in out.stdout.splitlines() if line.strip().startswith("$"))
    assert '<table class="parts">' in (tmp_path / "demo" / "run_report.html").read_text(encoding="utf-8")


def test_dry_run_refuses_a_stuck_input_the_task_never_reads():
    out = actgen(
        "run",
        MODELS / "recipes" / "assembly.json",
        "--cell",
        "dry",
        "--library",
        MODELS,
        "--stuck-input",
        "vacum_ok=false",
    )
    assert_bad_input(out, "'vacum_ok'")
    assert "read: vacuum_ok" in out.stderr and "succeeded" not in out.stdout


def test_run_refuses_an_option_the_chosen_cell_would_ignore(tmp_path: Path):
    record = tmp_path / "rec"
    out = actgen("run", MODELS / "recipes" / "assembly.json", "--cell", "dry", "--library", MODELS, "--record", record)
    assert_bad_input(out, "--record works only with --cell CELL.yaml")
    assert not record.exists() and "succeeded" not in out.stdout


def test_inputs_file_with_unknown_parameter_names_the_file(tmp_path: Path):
    inputs = tmp_path / "inputs.yaml"
    inputs.write_text("no_such_param: 1\n")
    gantt = tmp_path / "g.svg"
    out = actgen("simulate", MODELS, "--activity", "move_ptp", "--inputs", inputs, "--gantt", gantt)
    assert_bad_input(out, f"{inputs}: activity 'move_ptp' has no parameter 'no_such_param'")
    assert not gantt.exists()


def test_validating_a_folder_without_models_warns_instead_of_reporting_no_problems(tmp_path: Path):
    empty = tmp_path / "models"
    empty.mkdir()
    (empty / "notes.txt").write_text("not a model\n")
    out = actgen("validate", empty)
    assert f"{empty}: warning: no model files" in out.stdout
    assert "no problems found" not in out.stdout and "Traceback" not in out.stderr


def test_recipe_outside_a_model_tree_without_library_says_which_library_is_missing(tmp_path: Path):
    recipe = tmp_path / "recipe.json"
    recipe.write_text((MODELS / "recipes" / "assembly.json").read_text())
    out = actgen("run", recipe, "--cell", "dry", cwd=tmp_path)
    assert_bad_input(out, f"{recipe}: no model library")
    assert "--library DIR" in out.stderr and "succeeded" not in out.stdout
