"""The report in a real headless Chromium: the player's highlighted nodes against the JSON the
commands print, findings jumping the player, the Gantt's hover, the code beside the model, and
no console error on the reports of every shipped skill, the demo run and three broken models."""

from __future__ import annotations

import json
import time

import pytest
from tests.report.conftest import ROOT, cli
from tests.report.fj import write_fj

DEADLOCK = ROOT / "tests" / "verify" / "data" / "deadlock.yaml"
BROKEN = ("deadlock", "lane_conflict", "improper_completion")


def test_simulation_player_steps_through_the_json_trace_and_ends_on_the_stuck_nodes(open_report, tmp_path, capsys):
    report = tmp_path / "sim.html"
    assert cli("simulate", DEADLOCK, "--input", "ok=false", "--json", "--html", report) == 1
    payload = json.loads(capsys.readouterr().out)
    assert payload["status"] == "deadlock"
    page = open_report(report)
    view = "deadlock_model"
    events = sorted(enumerate(payload["events"]), key=lambda pair: (pair[1]["start"], pair[0]))
    assert page.nodes(view, "current") == [events[0][1]["node"]]
    for _, event in events[1:]:
        page.click(view, "button.next")
        assert page.nodes(view, "current") == [event["node"]]
    page.click(view, "button.next")  # the end of the run: where it is stuck
    assert page.nodes(view, "bad") == sorted({entry["node"] for entry in payload["stuck"]}) == ["both"]
    assert "deadlock" in page.page.inner_text(f'section.view[data-view="{view}"] .step-label')
    page.page.screenshot(path=str(tmp_path / "simulation_end.png"), full_page=True)


def test_counterexample_player_and_finding_click(open_report, tmp_path, capsys):
    report = tmp_path / "verify.html"
    assert cli("verify", DEADLOCK, "--activity", "deadlock_model", "--json", "--html", report) == 1
    finding = json.loads(capsys.readouterr().out)["findings"][0]
    page = open_report(report)
    view = "deadlock_model"
    page.page.select_option(f'section.view[data-view="{view}"] select.trace-select', "finding-1")
    assert page.nodes(view, "current") == []  # the initial marking: nothing fired yet
    for label in finding["trace"]:
        page.click(view, "button.next")
        assert page.nodes(view, "current") == [label.split("->")[0]]
    assert page.nodes(view, "bad") == sorted(finding["elements"])
    waiting = page.nodes(view, "active")
    assert "both" in waiting  # the join holds the token of the branch that arrived
    lane = page.page.eval_on_selector_all(
        f'section.view[data-view="{view}"] g.lane.bad', "els => els.map(e => e.dataset.lane)"
    )
    assert lane == [finding["lane"]]
    page.page.screenshot(path=str(tmp_path / "counterexample_end.png"), full_page=True)
    page.click(view, "button.first")
    page.click(view, "tr.finding")
    state = page.page.evaluate("window.actgenReport.state()")
    assert state == {"view": view, "trace": "finding-1", "step": 0}
    assert page.page.inner_text(f'section.view[data-view="{view}"] .step-no') == f"step 1 / {len(finding['trace']) + 1}"
    page.click(view, "button.play")  # plays to the end by itself, then stops
    last = len(finding["trace"])
    page.page.wait_for_function("(n) => window.actgenReport.state().step === n", arg=last, timeout=10_000)
    assert page.page.inner_text(f'section.view[data-view="{view}"] button.play') == "▶"
    assert page.nodes(view, "bad") == sorted(finding["elements"])
    page.page.fill(f'section.view[data-view="{view}"] input.scrub', "2")  # scrubbing moves the player too
    assert page.page.evaluate("window.actgenReport.state().step") == 2
    assert page.nodes(view, "current") == [finding["trace"][1].split("->")[0]]


def test_every_shipped_skill_opens_and_plays_without_console_errors(open_report, tmp_path):
    report = tmp_path / "skills.html"
    assert cli("report", ROOT / "activity_models", "--all", "--layer", "skill", "--out", report) == 0
    page = open_report(report)
    tabs = page.page.eval_on_selector_all("button.view-tab", "els => els.map(e => e.dataset.view)")
    assert len(tabs) == 7
    for view in tabs:
        page.page.click(f'button.view-tab[data-view="{view}"]')
        assert page.page.is_visible(f'section.view[data-view="{view}"] svg.diagram')
        page.click(view, "button.last")
        assert page.page.evaluate("window.actgenReport.state()")["view"] == view
        assert page.nodes(view, "bad") == []  # every shipped skill completes
    page.page.click('button.view-tab[data-view="pick"]')
    page.page.screenshot(path=str(tmp_path / "pick.png"), full_page=True)


def test_code_beside_the_model_shows_each_languages_lines_of_an_action(open_report, tmp_path):
    report = tmp_path / "pick.html"
    assert cli("report", ROOT / "activity_models", "--activity", "pick", "--out", report) == 0
    page = open_report(report)
    page.click("pick", 'g.node[data-node="to_grip"]')
    languages = page.page.eval_on_selector_all(".code-body .lang", "els => els.map(e => e.dataset.language)")
    assert languages == ["python", "krl", "urscript", "rapid"]
    hits = {
        lang: page.page.eval_on_selector_all(
            f'.code-body .lang[data-language="{lang}"] .line.hit', "els => els.map(e => e.textContent)"
        )
        for lang in languages
    }
    assert hits["python"] == []  # the skill runs as a robot case: no Python line of its own
    assert any("; to_grip: move_lin" in line for line in hits["krl"]) and any("LIN tgt" in line for line in hits["krl"])
    assert any("movel(" in line for line in hits["urscript"]) and any("MoveL" in line for line in hits["rapid"])
    assert not any("to_approach" in line for lang in languages for line in hits[lang])
    page.page.screenshot(path=str(tmp_path / "code.png"), full_page=True)


def test_gantt_hover_names_node_lane_start_and_end(open_report, tmp_path):
    report = tmp_path / "assembly.html"
    assert cli("report", ROOT / "activity_models", "--no-verify", "--no-code", "--out", report) == 0
    page = open_report(report)
    bar = page.page.locator('section.view[data-view="assembly"] rect.g-bar[data-lane="robot"]').first
    bar.hover()
    text = page.page.inner_text("#tooltip")
    data = bar.evaluate("e => ({...e.dataset})")
    assert page.page.is_visible("#tooltip")
    assert data["node"] in text and "lane robot" in text and f"{data['start']} s" in text and f"{data['end']} s" in text
    legend = page.page.inner_text('section.view[data-view="assembly"] .gantt-box .legend')
    assert "lane robot" in legend and "critical path" in legend


def test_demo_run_report_shows_per_skill_status_parts_and_pictures(open_report, tmp_path, capsys):
    run_json = tmp_path / "run.json"
    assert (
        cli(
            "run",
            ROOT / "activity_models" / "recipes" / "assembly.json",
            "--cell",
            "dry",
            "--json",
            "--html",
            tmp_path / "run.html",
        )
        == 0
    )
    run = json.loads(capsys.readouterr().out)
    page = open_report(tmp_path / "run.html")
    rows = page.page.eval_on_selector_all(
        "#run table.skills tbody tr", "els => els.map(e => e.children[2].textContent)"
    )
    assert rows == [skill["status"] for skill in run["skills"]] and len(rows) == 6
    run["parts"] = [
        {"id": "block1", "position_error_mm": 0.4, "orientation_error_deg": 0.1},
        {"id": "block2", "position_error_mm": 7.5, "orientation_error_deg": 0.2},
    ]
    run_json.write_text(json.dumps(run))
    pictures = tmp_path / "record"
    pictures.mkdir()
    import matplotlib.pyplot as plt

    plt.imsave(pictures / "camera.png", [[0.0, 1.0], [1.0, 0.0]])
    assert (
        cli(
            "report",
            ROOT / "activity_models",
            "--activity",
            "pick",
            "--run",
            run_json,
            "--pictures",
            pictures,
            "--out",
            tmp_path / "parts.html",
        )
        == 0
    )
    page = open_report(tmp_path / "parts.html")
    verdicts = page.page.eval_on_selector_all("#run table.parts tbody tr", "els => els.map(e => e.className)")
    assert verdicts == ["within", "outside"]
    assert page.page.evaluate("document.querySelector('#run .pictures img').naturalWidth") == 2


@pytest.mark.parametrize("name", BROKEN)
def test_broken_variants_open_and_each_finding_jumps_the_player(open_report, tmp_path, capsys, name):
    report = tmp_path / f"{name}.html"
    model = ROOT / "tests" / "verify" / "data" / f"{name}.yaml"
    assert cli("verify", model, "--json", "--html", report) == 1
    results = json.loads(capsys.readouterr().out)["results"]
    page = open_report(report)
    for result in results:
        view = result["activity"]
        page.page.click(f'button.view-tab[data-view="{view}"]')
        rows = page.page.locator(f'section.view[data-view="{view}"] tr.finding')
        assert rows.count() == len(result["findings"]) > 0
        for number, finding in enumerate(result["findings"], 1):
            rows.nth(number - 1).click()
            assert page.page.evaluate("window.actgenReport.state()") == {
                "view": view,
                "trace": f"finding-{number}",
                "step": 0,
            }
            page.click(view, "button.last")
            top = sorted({element.split("/")[0] for element in finding["elements"]})
            assert page.nodes(view, "bad") == [n for n in top if n in page.nodes(view, "bad")] and page.nodes(
                view, "bad"
            )
        page.page.screenshot(path=str(tmp_path / f"{name}.png"), full_page=True)


def test_fj_8_5_report_loads_and_steps_within_a_generous_bound(open_report, tmp_path):
    """A sanity bound only: benchmarks/bench_report.py measures and prints the figures (goals: load
    under 2 s, a step under 16 ms)."""
    model = write_fj(tmp_path, 8, 5, deadlock=True)
    report = tmp_path / "fj.html"
    assert cli("report", model, "--out", report) == 0
    began = time.perf_counter()
    page = open_report(report)
    loaded = time.perf_counter() - began
    for trace in ("simulation", "finding-1"):
        steps = page.page.evaluate(
            """(trace) => {
            const r = window.actgenReport;
            r.trace(trace);
            const n = document.querySelector('section.view:not([hidden]) .scrub').max * 1 + 1;
            const t0 = performance.now();
            for (let i = 0; i < n; i++) { r.go(i); document.body.getBoundingClientRect(); }
            return {n, ms: (performance.now() - t0) / n};
        }""",
            trace,
        )
        assert steps["n"] > 40 and steps["ms"] < 100
    assert loaded < 10
    assert page.nodes("fj", "bad") == ["both"]


def test_no_two_texts_overlap_as_chromium_renders_every_shipped_diagram(open_report, tmp_path):
    """The pixel test: the rendered boxes of every text (node names, op lines, guards, pins, lane
    names) of every shipped diagram; no two overlap and every box's text fits inside its box."""
    report = tmp_path / "all.html"
    assert cli("report", ROOT / "activity_models", "--all", "--no-verify", "--no-code", "--out", report) == 0
    page = open_report(report)
    views = page.page.eval_on_selector_all("button.view-tab", "els => els.map(e => e.dataset.view)")
    assert len(views) == 19
    for view in views:
        page.page.click(f'button.view-tab[data-view="{view}"]')
        found = page.page.evaluate(
            """(view) => {
            const svg = document.querySelector(`section.view[data-view="${view}"] svg.diagram`);
            const box = (e) => { const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
            const texts = [...svg.querySelectorAll('text:not(.title)')].map(e => ({t: e.textContent, b: box(e)}));
            const meet = (a, b) => a[0] < b[2] - 0.5 && b[0] < a[2] - 0.5 && a[1] < b[3] - 0.5 && b[1] < a[3] - 0.5;
            const overlaps = [];
            for (let i = 0; i < texts.length; i++)
                for (let j = i + 1; j < texts.length; j++)
                    if (meet(texts[i].b, texts[j].b)) overlaps.push(texts[i].t + ' / ' + texts[j].t);
            const spills = [];
            svg.querySelectorAll('g.node').forEach((g) => {
                const shape = g.querySelector('.shape.action, .shape.call, .shape.signal');
                if (!shape) return;
                const s = box(shape);
                g.querySelectorAll('text').forEach((t) => {
                    const b = box(t);
                    if (b[0] < s[0] || b[2] > s[2]) spills.push(t.textContent);
                });
            });
            return {count: texts.length, overlaps, spills};
        }""",
            view,
        )
        assert found["count"] > 3 and found["overlaps"] == [] and found["spills"] == [], (view, found)


@pytest.mark.sim
def test_report_of_a_pybullet_run_shows_its_part_errors_and_pictures(open_report, tmp_path, recorded_assembly_run):
    """The demo's run in the pybullet cell (its own process) with --record and --html: the
    report's parts table holds the run's own part errors and the recorded pictures are inlined."""
    folder, done = recorded_assembly_run  # tests/conftest.py; the umask test reads the same run's files
    record, report = folder / "rec", folder / "run.html"
    assert done.returncode in (0, 1), done.stderr
    run = json.loads(done.stdout)
    page = open_report(report)
    rows = page.page.eval_on_selector_all(
        "#run table.parts tbody tr", "els => els.map(e => [e.children[0].textContent, e.children[2].textContent])"
    )  # part, placed by, position error
    assert rows == [[part["id"], str(part["position_error_mm"])] for part in run["parts"]] and rows
    pictures = sorted(p.name for p in record.rglob("*.png"))
    shown = page.page.eval_on_selector_all("#run .pictures img", "els => els.map(e => [e.alt, e.naturalWidth > 0])")
    assert pictures and [name for name, _ in shown] == pictures[:24] and all(ok for _, ok in shown)
    page.page.screenshot(path=str(tmp_path / "pybullet_run.png"), full_page=True)
