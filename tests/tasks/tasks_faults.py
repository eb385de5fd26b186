"""The fault scripts every runner of the shipped tree is compared on, and the interpreter's answer
(a module of its own: ``conftest`` names clash across folders)."""

from __future__ import annotations

from actgen.recipe import check_recipe
from actgen.runtime import open_backend
from actgen.runtime.faults import parse_fault
from actgen.runtime.tree_run import run_tree

FAULT_SCRIPTS = [
    [],
    ["4:grip_miss", "6:localization_failure"],
    ["4:grip_miss:3"],
    ["1:device_error"],
    ["6:localization_failure", "7:localization_failure"],
    ["2:timeout"],
]


def interpreter_attempts(library, data, faults) -> tuple[str, list[tuple[int, bool]]]:
    """The task interpreter on the dry cell: its status and every attempt as (order, succeeded)."""
    recipe = check_recipe(data, library).raise_for_errors()
    with open_backend("dry", recipe, library, {"stuck_inputs": {}}) as backend:
        report = run_tree(recipe, library, backend, faults=[parse_fault(f) for f in faults])
    return report.status, [
        (s["order"], s["status"] == "succeeded") for s in report.to_json()["skills"] if s["status"] != "skipped"
    ]
