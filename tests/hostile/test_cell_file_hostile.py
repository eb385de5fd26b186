"""Cell files: NaN, Inf, huge numbers, inverted boxes, duplicate ids and I/O numbers a controller
does not have are refused at load with file, line and field, before any simulator or generator."""

from __future__ import annotations

import math

import pytest
from hostile_helpers import CELL, RECIPE, assert_bad_input, cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from actgen.cell import IO_RANGES, load_cell
from actgen.errors import ModelError

SHIPPED = CELL.read_text(encoding="utf-8")

# (old text, new text, the element the diagnostic names)
BAD_CELLS = {
    "nan home joint": ("home_joints: [1.0,", "home_joints: [.nan,", "robot.home_joints.0"),
    "inf home joint": ("home_joints: [1.0,", "home_joints: [.inf,", "robot.home_joints.0"),
    "huge part size": (
        "size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.03",
        "size: [1e300, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.03",
        "parts.0.size",
    ),
    "nan part size": (
        "size: [0.06, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.03",
        "size: [.nan, 0.04, 0.03], mass: 0.2, start: {position: [0.62, -0.03",
        "parts.0.size.0",
    ),
    "nan table size": ("size: [0.8, 1.2, 0.05]", "size: [0.8, .nan, 0.05]", "table.size.1"),
    "nan grip distance": ("grip_distance: 0.004", "grip_distance: .nan", "tool.grip_distance"),
    "zero grip distance": ("grip_distance: 0.004", "grip_distance: 0", "tool.grip_distance"),
    "nan frame": (
        "tracker: {position: [1.2, 0.0, 0.8]",
        "tracker: {position: [.nan, 0.0, 0.8]",
        "frames.tracker.position.0",
    ),
    "position 1e308": (
        "robot_base: {position: [0.0, 0.0, 0.0]}",
        "robot_base: {position: [1e308, 0.0, 0.0]}",
        "frames.robot_base.position",
    ),
    "zero quaternion": (
        "quaternion: [0.0, 0.0, 0.0, 1.0]}\n  mass",
        "quaternion: [0.0, 0.0, 0.0, 0.0]}\n  mass",
        "tool.tcp.quaternion",
    ),
    "inverted workspace": ("workspace_min: [-1.1, -1.1, -0.02]", "workspace_min: [-1.1, 1.5, -0.02]", "limits"),
    "duplicate part ids": ("{id: block_2,", "{id: block_1,", "parts"),
    "tiny time step": ("time_step: 0.004166666666666667", "time_step: 1e-9", "sim.time_step"),
    "camera near beyond far": ("near: 0.3", "near: 2.5", "camera"),
    "negative output": ("outputs: {vacuum: 1}", "outputs: {vacuum: -1}", "io.outputs"),
    "huge output": ("outputs: {vacuum: 1}", "outputs: {vacuum: 99999999999}", "io.outputs"),
    "krl input 0": ("inputs: {vacuum_ok: 1}", "inputs: {vacuum_ok: 0}", "io"),  # KRL $IN starts at 1
    "bad token": (
        "robot: {controller: krl, host: 127.0.0.1, port: 54600}",
        "robot: {controller: krl, host: 127.0.0.1, port: 54600, token: secret}",
        "deployment.robot.token",
    ),
}


@pytest.mark.parametrize("name", sorted(BAD_CELLS))
def test_a_bad_cell_is_refused_with_its_line_and_field(tmp_path, name):
    old, new, element = BAD_CELLS[name]
    assert old in SHIPPED
    text = SHIPPED.replace(old, new, 1)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(ModelError) as caught:
        load_cell(bad)
    [diagnostic] = caught.value.diagnostics
    rows = text.splitlines()
    if element in ("limits", "camera", "io", "parts"):  # a check across fields names its section
        line = next(i for i, row in enumerate(rows, start=1) if row.startswith(f"{element}:"))
    else:
        line = next(i for i, row in enumerate(rows, start=1) if new.splitlines()[0] in row)
    assert diagnostic.element == element
    assert (diagnostic.location.file, diagnostic.location.line) == (str(bad), line)


def test_io_numbers_follow_each_languages_range():
    # the documented ranges (docs/security.md, docs/cell.md)
    assert IO_RANGES == {"krl": (1, 4096), "urscript": (0, 7), "rapid": (0, 65535)}


@pytest.mark.parametrize(
    "controller, number, ok",
    [
        ("krl", 4096, True),
        ("krl", 4097, False),
        ("krl", 0, False),
        ("urscript", 7, True),
        ("urscript", 8, False),
        ("urscript", 0, True),
        ("rapid", 0, True),
        ("rapid", 65535, True),
    ],
)
def test_a_cells_io_numbers_are_checked_for_its_robot_language(tmp_path, controller, number, ok):
    text = SHIPPED.replace("controller: krl", f"controller: {controller}").replace(
        "outputs: {vacuum: 1}", f"outputs: {{vacuum: {number}}}"
    )
    path = tmp_path / "cell.yaml"
    path.write_text(text)
    if ok:
        assert load_cell(path).io.outputs["vacuum"] == number
    else:
        with pytest.raises(ModelError, match=rf"{controller} has no digital output {number}"):
            load_cell(path)


@pytest.mark.parametrize("target, number", [("urscript", 9), ("krl", 0)])
def test_generate_refuses_an_io_number_the_target_controller_lacks(tmp_path, target, number):
    """The cell's own robot lane is RAPID (any number is a signal name), the target is not: no
    ``set_standard_digital_out(9, True)`` or ``$OUT[0]`` is ever written."""
    cell = tmp_path / "cell.yaml"
    cell.write_text(
        SHIPPED.replace("controller: krl", "controller: rapid").replace(
            "outputs: {vacuum: 1}", f"outputs: {{vacuum: {number}}}"
        )
    )
    out = tmp_path / "out"
    done = cli("generate", MODELS_ARG, "--target", target, "--cell", cell, "--out", out)
    assert_bad_input(done, f"digital output 'vacuum' = {number}")
    assert not out.exists() or not any(out.rglob("*.script")) and not any(out.rglob("*.src"))


MODELS_ARG = str(CELL.parents[1])


def test_run_and_generate_refuse_a_nan_cell_at_once(tmp_path):
    cell = tmp_path / "cells" / "nan.yaml"
    cell.parent.mkdir()
    cell.write_text(SHIPPED.replace("home_joints: [1.0,", "home_joints: [.nan,"))
    done = cli("run", RECIPE, "--cell", cell)  # used to hang in IK, where Ctrl-C could not stop it
    assert_bad_input(done, f"{cell}:14", "robot.home_joints.0", "finite number")
    done = cli("generate", MODELS_ARG, "--target", "krl", "--cell", cell, "--out", tmp_path / "out")
    assert_bad_input(done, "robot.home_joints.0")


NUMBER_FIELDS = [
    "grip_distance: 0.004",
    "cup_radius: 0.012",
    "length: 0.045",
    "fov_deg: 35",
    "near: 0.3",
    "far: 2.0",
    "max_joint_speed: 1.5",
    "ptp_speed: 1.0",
    "tcp_speed: 0.5",
    "dwell_s: 60",
    "timeout_s: 60",
]


@settings(max_examples=60, deadline=5000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    field=st.sampled_from(NUMBER_FIELDS),
    value=st.one_of(
        st.sampled_from([".nan", ".inf", "-.inf", "1e400", "-1e400", "1e308", "-1", "0", "1e-300"]),
        st.floats(allow_nan=False, allow_infinity=False).map(repr),
    ),
)
def test_any_number_in_a_cell_is_finite_and_in_range_or_refused_with_its_line(tmp_path, field, value):
    key = field.split(":")[0]
    text = SHIPPED.replace(field, f"{key}: {value}", 1)
    path = tmp_path / "fuzz.yaml"
    path.write_text(text)
    try:
        cell = load_cell(path)
    except ModelError as exc:
        assert all(d.location.line is not None and d.location.file == str(path) for d in exc.diagnostics)
        return
    numbers = [
        cell.tool.grip_distance,
        cell.tool.cup_radius,
        cell.tool.length,
        cell.camera.fov_deg,
        cell.camera.near,
        cell.camera.far,
        cell.robot.max_joint_speed,
        cell.limits.ptp_speed,
        cell.limits.tcp_speed,
        cell.limits.dwell_s,
        cell.limits.timeout_s,
    ]
    assert all(math.isfinite(n) and 0 <= n <= 3600 for n in numbers)


@pytest.mark.parametrize(
    "target, spelling", [("krl", "$OUT[{n}] = TRUE"), ("urscript", "set_standard_digital_out({n}, True)")]
)
def test_each_generation_in_one_process_writes_its_own_cells_io_numbers(tmp_path, target, spelling):
    """Jinja folded ``{{ "vacuum"|io_out }}`` into the cached template: the second cell in a
    process got the first cell's output number."""
    for number in (3, 6):
        cell = tmp_path / f"cell{number}.yaml"
        cell.write_text(SHIPPED.replace("outputs: {vacuum: 1}", f"outputs: {{vacuum: {number}}}"))
        out = tmp_path / f"out{number}"
        assert cli("generate", MODELS_ARG, "--target", target, "--cell", cell, "--out", out).returncode == 0
        text = "".join(p.read_text() for p in (out / target).iterdir())
        assert spelling.format(n=number) in text
        assert spelling.format(n=3 if number == 6 else 6) not in text
