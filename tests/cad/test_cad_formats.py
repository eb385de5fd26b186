"""The annotation strings and the CAD session file (plain Python: no OpenCascade here)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from cad_helpers import ROOT, SESSION, TASK
from hypothesis import given
from hypothesis import strategies as st

from actgen.cad.annotations import SkillAnnotation, is_annotation, parse_annotation, task_sequence
from actgen.cad.assembly import make_id, safe_name
from actgen.cad.session import load_session
from actgen.errors import InputError, ModelError

segment = st.from_regex(r"[A-Za-z0-9_][A-Za-z0-9_.\-]{0,20}", fullmatch=True)
part_ids = st.builds(lambda p, i, a: f"{p}/{i}|{a}", segment, segment, segment)


@given(
    st.integers(1, 10_000),
    st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,20}", fullmatch=True),
    st.lists(part_ids, min_size=1, max_size=4),
)
def test_annotation_strings_round_trip(order, skill, targets):
    annotation = SkillAnnotation(order, skill, tuple(targets))
    text = annotation.format()
    assert is_annotation(text) and ";".join(targets) in text
    assert parse_annotation(text, "f.step") == annotation


@pytest.mark.parametrize(
    "text, problem",
    [
        ("pick block_1", "must start with 'actgen-skill'"),
        ("actgen-skill order=0 type=pick targets=a/b|c", "order must be a positive integer"),
        ("actgen-skill order=2 type=pick", "missing targets"),
        ("actgen-skill order=2 type=pick targets=a/b|c order=3", "'order' given twice"),
        ("actgen-skill order=2 type=pick targets=a/b|c colour=red", "unexpected 'colour=red'"),
        ("actgen-skill order=2 type=3pick targets=a/b|c", "is not a skill name"),
        ("actgen-skill order=2 type=place targets=a/b|c;block_1", "'block_1' is not a part id"),
        ("actgen-skill order=2 type=place targets=a/b|c;", "'' is not a part id"),
    ],
)
def test_malformed_annotations_are_named(text, problem):
    with pytest.raises(InputError) as caught:
        parse_annotation(text, 'x.step: metadata of part "block"')
    message = str(caught.value)
    assert message.startswith('x.step: metadata of part "block": annotation') and problem in message


def test_names_become_code_safe_id_segments():
    assert make_id("base plate", "plate #1", "Zelle/Ä") == "base_plate/plate__1|Zelle__"
    assert safe_name(".hidden") == "_.hidden"
    long = "x" * 100
    assert len(safe_name(long)) == 64 and safe_name(long) != safe_name("x" * 99)  # shortened with a hash


def test_task_sequence_is_the_linear_flow_of_the_task():
    name, steps = task_sequence(TASK)
    assert name == "assembly"
    assert [s.node for s in steps] == [
        "pick_block1",
        "place_block1",
        "pick_block2",
        "place_block2",
        "pick_block3",
        "place_block3",
    ]
    assert [s.skill for s in steps] == ["pick_localized", "place"] * 3


def test_shipped_session_loads():
    session = load_session(SESSION)
    assert set(session.rules) == {"pick_localized", "place"}
    assert session.resolve(session.data.task) == TASK.resolve()


def test_session_problems_are_reported_with_their_lines(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "cad_session: 1\n"
        "task: t.yaml\n"
        "cell: c.yaml\n"
        "rules:\n"
        "  pick:\n"
        "    grip: {select: {face: 1, face_normal: [0, 0, 1]}}\n"
        "    depart: {relative_to: grip, offset: {translate: [0, 0]}}\n"
        "    features: {features: [{id: 9bad, kind: closed_curve, select: {face: 2}}]}\n"
    )
    with pytest.raises(ModelError) as caught:
        load_session(bad)
    found = {(d.location.line, d.element) for d in caught.value.diagnostics}
    assert (6, "rules.pick.grip.select") in found
    assert (7, "rules.pick.depart.offset.translate") in found
    assert any(line == 8 and "features" in element for line, element in found)
    assert "exactly one of face, face_normal, vertices, edges (got face, face_normal)" in str(caught.value)


def test_cad_modules_import_without_opencascade():
    code = (
        "import sys, actgen.cad.annotations, actgen.cad.assembly, actgen.cad.geometry, actgen.cad.recipe, "
        "actgen.cad.rules, actgen.cad.session, actgen.cad.stepnotes, actgen.cad.view, actgen.cli.cad; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'OCP'))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_reading_an_assembly_does_not_import_the_recipe_package():
    """``cad parts`` needs the assembly and its geometry, not recipes (about 0.5 s of the command);
    the STEP reader of recipe sessions is registered by ``actgen.cad.step_reader`` only."""
    code = (
        "import sys, actgen.cad.assembly, actgen.cad.geometry, actgen.cli.cad; "
        "print(sorted(m for m in sys.modules if m.startswith('actgen.recipe')))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
    code = (
        "import actgen.cad.step_reader; from actgen.recipe.session_parts import GEOMETRY_READERS; "
        "print(GEOMETRY_READERS['step'].__module__)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "actgen.cad.geometry"


def test_a_crash_in_a_batch_fails_its_tests_not_the_session():
    from cad_helpers import batch, code

    with pytest.raises(AssertionError, match="the batch process died"):
        batch([code("fine", "emit(1)"), code("segfault", "import ctypes; ctypes.string_at(0)")])
    assert batch([code("fine", "emit(1)")])[0].result() == 1
