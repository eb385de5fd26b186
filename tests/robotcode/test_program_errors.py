"""Errors a robot programmer understands: each names the program's file and line, and the robot
stops (refused programs never start; stopped programs command no further motion)."""

from __future__ import annotations

import pytest
from robotcode_helpers import RecordingCell

from actgen.cell import IoSpec
from actgen.languages import load_program
from actgen.languages.urscript.runtime import LOOP_GUARD
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.errors import ProgramRefused
from actgen.robotcode.program import ProgramRun


def _write(tmp_path, name: str, text: str):
    path = tmp_path / name
    path.write_text(text)
    return path


def _run(path, cell=None) -> tuple[ProgramRun, RecordingCell]:
    cell = cell or RecordingCell()
    program, lang = load_program(path)
    run = ProgramRun(program, lang, RobotBridge(cell, IoSpec()))
    run.run()
    return run, cell


def _refused(path) -> ProgramRefused:
    with pytest.raises(ProgramRefused) as caught:
        load_program(path)
    return caught.value


def test_krl_undeclared_variable_long_identifier_and_late_declaration(tmp_path):
    path = _write(
        tmp_path,
        "bad.src",
        "DEF bad()\n  DECL INT i\n  i = j + 1\n  DECL INT k\n  DECL INT a_name_that_is_far_too_long_for_krl\nEND\n",
    )
    refused = _refused(path)
    found = {(p.line, p.code) for p in refused.problems}
    assert found == {(3, "undeclared"), (4, "declaration-order"), (5, "declaration-order"), (5, "identifier-length")}
    assert f"{path}:3: variable 'j' is not declared" in str(refused)


def test_krl_type_error_stops_the_program_before_the_next_motion(tmp_path):
    path = _write(
        tmp_path,
        "types.src",
        "DEF types()\n  DECL BOOL b\n  PTP {X 400, Y 0, Z 300, A 0, B 90, C 0}\n  b = 5\n"
        "  LIN {X 400, Y 0, Z 200, A 0, B 90, C 0}\nEND\n",
    )
    run, cell = _run(path)
    assert run.error is not None and run.error.code == "type" and run.error.line == 4
    assert "BOOL cannot take the integer 5" in run.error.message
    assert len(cell.motions()) == 1


def test_krl_operator_priority_is_the_controllers_comparisons_bind_last(tmp_path):
    # KSS evaluates AND before ==, so "i > 0 AND i < 5" is "i > (0 AND i) < 5": a type error
    path = _write(
        tmp_path,
        "precedence.src",
        "DEF precedence()\n  DECL INT i\n  i = 2\n  IF i > 0 AND i < 5 THEN\n    i = 3\n  ENDIF\nEND\n",
    )
    run, _ = _run(path)
    assert run.error is not None and run.error.line == 4 and run.error.code == "type"
    fixed = _write(
        tmp_path,
        "prio2.src",
        "DEF prio2()\n  DECL INT i\n  i = 2\n  IF (i > 0) AND (i < 5) THEN\n    i = 3\n  ENDIF\nEND\n",
    )
    run, _ = _run(fixed)
    assert run.error is None


def test_krl_reading_a_never_assigned_variable_is_an_error(tmp_path):
    path = _write(tmp_path, "invalid.src", "DEF invalid()\n  DECL REAL x, y\n  y = x * 2\nEND\n")
    run, _ = _run(path)
    assert run.error.code == "invalid-value" and run.error.line == 3


def test_an_unreachable_pose_stops_the_program_at_its_motion(tmp_path):
    path = _write(
        tmp_path,
        "reach.src",
        "DEF reach()\n  PTP {X 400, Y 0, Z 300, A 0, B 90, C 0}\n  LIN {X 4000, Y 0, Z 300, A 0, B 90, C 0}\n"
        "  LIN {X 400, Y 0, Z 200, A 0, B 90, C 0}\nEND\n",
    )
    run, cell = _run(path)
    assert run.error.code == "device" and run.error.line == 3 and "out of reach" in run.error.message
    assert [r.args["target"]["position"][0] for r in cell.motions()] == [0.4, 4.0]  # the third motion never comes


def test_urscript_loop_without_a_waiting_call_is_stopped_as_an_infinite_loop(tmp_path):
    path = _write(
        tmp_path,
        "spin.script",
        "def spin():\n  x = 0\n  movel(p[0.4, 0, 0.3, 0, 3.14, 0], a=1.2, v=0.25)\n  while True:\n    x = x + 1\n"
        "  end\n  movel(p[0.4, 0, 0.2, 0, 3.14, 0], a=1.2, v=0.25)\nend\nspin()\n",
    )
    run, cell = _run(path)
    assert run.error.code == "infinite-loop" and run.error.line == 4
    assert len(cell.motions()) == 1
    waiting = _write(
        tmp_path,
        "wait.script",
        f"def wait():\n  x = 0\n  while x < {LOOP_GUARD + 1000}:\n    x = x + 1\n    sync()\n  end\nend\nwait()\n",
    )  # more iterations than the guard allows a loop that takes no time
    run, _ = _run(waiting)
    assert run.error is None and run.interp.globals.values["x"] == LOOP_GUARD + 1000


def test_urscript_reading_an_undefined_name_is_refused(tmp_path):
    path = _write(tmp_path, "undef.script", "def undef():\n  x = y + 1\nend\nundef()\n")
    refused = _refused(path)
    assert [(p.line, p.code) for p in refused.problems] == [(2, "undeclared")]


def test_rapid_strings_over_80_characters(tmp_path):
    literal = _write(
        tmp_path, "Lit.mod", 'MODULE Lit\n  PROC main()\n    TPWrite "' + "x" * 81 + '";\n  ENDPROC\nENDMODULE\n'
    )
    refused = _refused(literal)
    assert [(p.line, p.code) for p in refused.problems] == [(3, "string-length")]
    grown = _write(
        tmp_path,
        "Grow.mod",
        'MODULE Grow\n  VAR string s := "";\n  PROC main()\n    WHILE TRUE DO\n      s := s + "0123456789";\n'
        "    ENDWHILE\n  ENDPROC\nENDMODULE\n",
    )
    run, _ = _run(grown)
    assert run.error.code == "string-length" and run.error.line == 5
    assert run.interp.globals.values["S"] == "0123456789" * 8


def test_rapid_unnormalised_quaternion_is_not_moved_to(tmp_path):
    path = _write(
        tmp_path,
        "Quat.mod",
        "MODULE Quat\n  CONST robtarget p := [[400,0,300],[0.5,0,0.5,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];\n"
        "  PROC main()\n    MoveL p, v100, fine, tool0;\n  ENDPROC\nENDMODULE\n",
    )
    run, cell = _run(path)
    assert run.error.code == "orientation" and run.error.line == 4 and cell.motions() == []


def test_rapid_error_handler_retry_and_raise_to_the_caller(tmp_path):
    path = _write(
        tmp_path,
        "Err.mod",
        """MODULE Err
  VAR num divisor := 0;
  VAR num result := 0;
  VAR num handled := 0;
  PROC main()
    Divide;
    Inner;
  ERROR
    IF ERRNO = ERR_WAIT_MAXTIME THEN
      handled := handled + 10;
      TRYNEXT;
    ENDIF
  ENDPROC
  PROC Divide()
    result := 12 / divisor;
  ERROR
    IF ERRNO = ERR_DIVZERO THEN
      divisor := 4;
      handled := handled + 1;
      RETRY;
    ENDIF
  ENDPROC
  PROC Inner()
    AliasIO "DI_1", sig;
    WaitDI sig, 1 \\MaxTime:=0.5;
  ERROR
    RAISE;
  ENDPROC
  VAR signaldi sig;
ENDMODULE
""",
    )
    run, _ = _run(path, RecordingCell(grips=False))
    assert run.error is None
    values = run.interp.globals.values
    assert values["RESULT"] == 3.0 and values["HANDLED"] == 11.0


def test_rapid_unhandled_socket_error_stops_with_its_error_number(tmp_path):
    path = _write(
        tmp_path,
        "Sock.mod",
        "MODULE Sock\n  VAR socketdev s;\n  VAR string rx;\n  PROC main()\n    SocketCreate s;\n"
        "    SocketReceive s \\Str:=rx;\n  ENDPROC\nENDMODULE\n",
    )
    run, _ = _run(path)
    assert run.error.line == 6 and "closed" in run.error.message


def test_rapid_signal_values_in_expressions_and_wait_until(tmp_path):
    path = _write(
        tmp_path,
        "Sig.mod",
        """MODULE Sig
  VAR signaldo doGrip;
  VAR signaldi diGripped;
  VAR bool late := FALSE;
  VAR num seen := -1;
  PROC main()
    AliasIO "DO_1", doGrip;
    AliasIO "DI_1", diGripped;
    SetDO doGrip, 1;
    WaitUntil diGripped = 1 \\MaxTime:=1;
    IF diGripped = 1 AND doGrip = 1 THEN
      seen := 1;
    ENDIF
    Reset doGrip;
    WaitUntil diGripped = 1 \\MaxTime:=0.5 \\TimeFlag:=late;
  ENDPROC
ENDMODULE
""",
    )
    run, cell = _run(path)
    assert run.error is None
    assert run.interp.globals.values["SEEN"] == 1.0 and run.interp.globals.values["LATE"] is True
    assert run.bridge.clock >= 0.5  # the second wait polled for its whole MaxTime in controller time
