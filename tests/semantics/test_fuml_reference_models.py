"""fUML models in Eclipse UML2 XMI (the project's Papyrus fixture ``tests/data/xmi/papyrus-fuml-
basics.uml``) run with the behaviour fUML prescribes; the real-tool moliz model gets the same
checks in ``tests/xmi/test_xmi_corpus.py`` when ``ACTGEN_XMI_CORPUS`` is set. The file lists
each activity's nodes twice (a ``node=`` attribute and ``<node>`` children): each must still run
exactly once."""

from __future__ import annotations

from pathlib import Path

import pytest

from actgen.library import Library
from actgen.semantics import Status, execute

PAPYRUS = Path(__file__).resolve().parents[1] / "data" / "xmi" / "papyrus-fuml-basics.uml"


@pytest.fixture(scope="module")
def basics() -> Library:
    return Library.load(PAPYRUS)


def _run(library: Library, name: str, inputs: dict | None = None):
    result = execute(library, name, inputs)
    assert result.status is Status.COMPLETED, result.message
    return result


def _labels(result) -> list[str]:
    return [e.label for e in result.events if e.kind.value == "action"]


def test_opaque_actions_run_once_each_in_order(basics):
    result = _run(basics, "sequence")
    assert _labels(result) == ["wake", "look", "report"]  # not "wake look wake"
    assert set(result.executions.values()) == {1}


def test_parameters_flow_to_outputs(basics):
    assert _run(basics, "passThrough", {"count": 1, "label": "x"}).outputs == {"countOut": 1, "labelOut": "x"}


def test_fork_join_order(basics):
    labels = _labels(_run(basics, "forkJoin"))
    assert labels[0] == "prepare" and labels[-1] == "finish" and sorted(labels[1:3]) == ["left", "right"]


@pytest.mark.parametrize(
    "name, output, value",
    [("answer", "answer", 42), ("callAnswer", "value", 42), ("sum", "total", 42), ("compare", "bigger", True)],
)
def test_values_calls_and_library_functions(basics, name, output, value):
    assert _run(basics, name).outputs[output] == value


def test_decision_merge_takes_one_branch(basics):
    assert _labels(_run(basics, "decideMerge")) == ["specify false", "whenFalse", "after"]


def test_decision_with_a_decision_input_flow(basics):
    assert _labels(_run(basics, "decisionInput")) == ["specify 3", "three"]
