"""``actgen multirobot verify|simulate``: exit codes, output, bad input; the demo's caught stage."""

from __future__ import annotations

import json

from multirobot_helpers import CELL, MODELS, TASKS

from actgen.cli import main
from actgen.cli.demo import stages

COMMON = [str(MODELS), str(TASKS), "--cell", str(CELL)]


def test_verify_sound_task_exits_0(capsys):
    assert main(["multirobot", "verify", *COMMON, "--task", "two_robot_assembly"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("two_robot_assembly in two_robot_cell: sound")
    assert "zone middle_column: kr6 1 step(s), ur5e 1 step(s)" in out


def test_verify_without_interlock_exits_1_with_the_finding_and_trace(capsys):
    assert main(["multirobot", "verify", *COMMON, "--task", "two_robot_assembly_no_interlock", "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    conflict = next(f for f in report["findings"] if f["kind"] == "zone_conflict" and "middle_column" in f["message"])
    assert conflict["trace"] and conflict["line"] and conflict["file"].endswith("no_interlock.yaml")


def test_simulate_prints_the_makespan_and_writes_the_gantt(capsys, tmp_path):
    gantt = tmp_path / "g.svg"
    assert main(["multirobot", "simulate", *COMMON, "--task", "two_robot_assembly", "--gantt", str(gantt)]) == 0
    out = capsys.readouterr().out
    assert "makespan" in out and "critical path: " in out and "kr6:give_part" in out and gantt.stat().st_size > 1000


def test_a_bad_cell_exits_2_naming_file_and_line(capsys, tmp_path):
    bad = tmp_path / "cell.yaml"
    bad.write_text(
        CELL.read_text(encoding="utf-8").replace("    max: [-0.01, 0.34, 0.25]", "    max: [-0.01, 0.34, -0.25]"),
        encoding="utf-8",
    )
    assert (
        main(["multirobot", "verify", str(MODELS), str(TASKS), "--cell", str(bad), "--task", "two_robot_assembly"]) == 2
    )
    err = capsys.readouterr().err
    assert f"{bad}:" in err and "min must be below max" in err and "Traceback" not in err


def test_an_unknown_task_exits_2(capsys):
    assert main(["multirobot", "verify", *COMMON, "--task", "three_robot_assembly"]) == 2
    assert "unknown activity 'three_robot_assembly'" in capsys.readouterr().err


def test_expect_turns_a_task_that_must_be_refused_into_a_passing_check(capsys):
    unsafe = ["multirobot", "verify", *COMMON, "--task", "two_robot_assembly_no_interlock", "--expect", "zone_conflict"]
    assert main(unsafe) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "expected a zone_conflict finding: reported"
    safe = ["multirobot", "verify", *COMMON, "--task", "two_robot_assembly", "--expect", "zone_conflict"]
    assert main(safe) == 1
    assert capsys.readouterr().out.splitlines()[-1] == "expected a zone_conflict finding: NOT reported"


def test_the_demo_has_the_two_robot_stages():
    plan = stages(MODELS, MODELS.parent / "out" / "demo", quick=False)
    argv = [s.argv for s in plan if s.argv and s.argv[0] == "multirobot"]
    assert [a[1] for a in argv] == ["verify", "verify", "simulate", "run"]
    assert "--expect" in argv[1] and "two_robot_assembly_no_interlock" in argv[1]
    assert "--compare" in argv[3] and "one_robot_assembly" in argv[3]
    quick = stages(MODELS, MODELS.parent / "out" / "demo", quick=True)
    assert [s.argv[1] for s in quick if s.argv[:1] == ("multirobot",)] == ["verify", "verify", "simulate"]
