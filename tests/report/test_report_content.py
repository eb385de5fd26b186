"""The report file without a browser: self-contained and offline, model text escaped, the
player's steps read off the real trace and the verifier's net, the code map read off the
generated code, and bad input refused before anything is written."""

from __future__ import annotations

import asyncio
import json
import re

import pytest
from tests.report.conftest import ROOT, cli

from actgen.languages import generate, targets
from actgen.library import Library
from actgen.report.codemap import FILES, code_view, robot_lines
from actgen.report.steps import counterexample_steps, simulation_steps
from actgen.semantics import execute
from actgen.verify import Verifier

DEADLOCK = ROOT / "tests" / "verify" / "data" / "deadlock.yaml"
HOSTILE = """
activity: odd
layer: primitive
parameters: [{name: price, type: float, default: 5}]
lanes: [{name: "lane </script><b>"}]
nodes:
  - {id: start, kind: initial, lane: "lane </script><b>"}
  - {id: pay, kind: action, op: noop, name: "pay </script><script>alert(1)</script> & <!--",
     lane: "lane </script><b>", duration: 1}
  - {id: choose, kind: decision, lane: "lane </script><b>"}
  - {id: done, kind: final, lane: "lane </script><b>"}
  - {id: other, kind: flow_final, lane: "lane </script><b>"}
flow: [start, pay, choose]
edges:
  - {from: choose, to: done, guard: "price > 2"}
  - {from: choose, to: other, guard: else}
"""


def test_no_event_loop_is_left_running_by_the_browser_tests():
    """The browser tests (test_report_browser.py, run before this module) close Playwright's loop
    with their module: a session-wide browser left it marked running, and every later in-process
    ``asyncio.run`` (tests/opcua's CLI refusals) failed with "cannot be called from a running event loop"."""

    async def answer() -> int:
        await asyncio.sleep(0)
        return 42

    assert asyncio.run(answer()) == 42


def test_the_report_is_one_offline_file(tmp_path):
    out = tmp_path / "skills.html"
    assert cli("report", ROOT / "activity_models", "--all", "--layer", "skill", "--out", out) == 0
    text = out.read_text(encoding="utf-8")
    assert "default-src 'none'" in text  # the page may not fetch anything, even if it tried
    assert re.findall(r"https?://[^\s\"']+", text.replace('xmlns="http://www.w3.org/2000/svg"', "")) == []
    assert "<link" not in text and not re.search(r"\bsrc=\"(?!data:)", text)
    assert text.count("<svg") == 14  # a diagram and a Gantt per skill
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left behind


def test_model_text_is_escaped_everywhere(tmp_path):
    model = tmp_path / "odd.yaml"
    model.write_text(HOSTILE)
    out = tmp_path / "odd.html"
    assert cli("report", model, "--out", out) == 0
    text = out.read_text(encoding="utf-8")
    assert text.count("<script") == 2  # the data block and the page's own script, nothing from the model
    assert "alert(1)" in text and "<script>alert" not in text
    data = re.search(r'<script type="application/json" id="report-data">(.*?)</script>', text, re.S).group(1)
    assert "<" not in data and json.loads(data)["views"][0]["name"] == "odd"


def test_simulation_steps_follow_the_events_and_end_on_the_stuck_join():
    library = Library.load(DEADLOCK)
    activity = library.get("deadlock_model")
    result = execute(library, "deadlock_model", {"ok": False})
    steps = simulation_steps(result, activity)
    assert [s["current"] for s in steps[:-1]] == [[e.node] for e in sorted(result.events, key=lambda e: e.start)]
    assert steps[-1]["bad"] == ["both"] and steps[-1]["current"] == []
    edge = next(i for i, e in enumerate(activity.edges) if (e.source, e.target) == ("look", "both"))
    assert steps[-1]["edges"] == [edge]  # the token that waits at the join


def test_counterexample_steps_replay_the_trace_on_the_net():
    library = Library.load(DEADLOCK)
    verifier = Verifier(library)
    finding = verifier.verify("deadlock_model").findings[0]
    activity = library.get("deadlock_model")
    steps = counterexample_steps(verifier.net(activity), finding, activity)
    assert len(steps) == len(finding.trace) + 1
    assert [s["current"] for s in steps[1:]] == [[label.split("->")[0]] for label in finding.trace]
    assert steps[-1]["bad"] == ["both"] and steps[-1]["lane"] == "robot"
    # the join holds the branch that arrived; the flow final that just fired holds nothing
    assert set(steps[-1]["active"]) - set(steps[-1]["current"]) == {"both"} and steps[-1]["current"] == ["skip"]
    assert all("not replayable" not in s["label"] for s in steps)


def test_code_map_gives_each_node_its_own_lines_in_every_language(shipped_library):
    files = generate(shipped_library, targets()).files
    pick = shipped_library.get("pick")
    actions = [n.id for n in pick.nodes if n.kind.value in ("action", "call")]
    for language, mark in (("krl", ";"), ("urscript", "#"), ("rapid", "!")):
        found = robot_lines(files[FILES[language]], language, pick)
        lines = files[FILES[language]].splitlines()
        assert sorted(found["nodes"]) == sorted(actions)
        for node, numbers in found["nodes"].items():
            assert lines[numbers[0] - 1].strip().startswith(f"{mark} {node}: ")
            assert numbers == list(range(numbers[0], numbers[-1] + 1))
        every = [n for numbers in found["nodes"].values() for n in numbers]
        assert len(every) == len(set(every))
    views = code_view(files, shipped_library.get("pick_localized"))
    python = next(v for v in views if v["language"] == "python")
    assert sorted(python["nodes"]) == sorted(
        n.id for n in shipped_library.get("pick_localized").nodes if n.kind.value == "call"
    )


@pytest.mark.parametrize(
    "argv,message",
    [
        (["report", "activity_models", "--out", "{tmp}/r.txt"], "a report is an HTML file"),
        (["report", "activity_models", "--out", "{tmp}/missing/r.html"], "does not exist"),
        (
            ["report", "activity_models", "--run", "{tmp}/bad.json", "--out", "{tmp}/r.html"],
            "bad.json:1: not the JSON of `actgen run --json`",
        ),
        (["simulate", "tests/verify/data/deadlock.yaml", "--html", "{tmp}/r.svg"], "a report is an HTML file"),
        (["verify", "tests/verify/data/deadlock.yaml", "--html", "{tmp}/r.htm/x.html"], "does not exist"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(ROOT)
    (tmp_path / "bad.json").write_text("{not json")
    assert cli(*[a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]
