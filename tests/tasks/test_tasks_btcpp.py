"""BehaviorTree.CPP v4 export and import: the golden file, round trips, and refusals with
element and line."""

from __future__ import annotations

import json

import pytest
from lxml import etree
from tasks_paths import ROOT, TASKS_RECIPE

import forked_cli
from actgen.errors import ModelError
from actgen.exporters.btcpp import write_btcpp
from actgen.loaders.btcpp import parse_btcpp
from actgen.model.elements import Layer
from actgen.recipe import check_recipe

GOLDEN = ROOT / "tests" / "tasks" / "data" / "assembly_tasks.btcpp.xml"


def export(library, data) -> bytes:
    return write_btcpp(check_recipe(data, library).raise_for_errors().to_json(), library)


def skill_outputs(library):
    return {a.name: {o.name for o in a.outputs} for a in library.by_layer(Layer.SKILL)}


def test_the_export_matches_the_golden_file(library, tasks):
    assert export(library, tasks).decode() == GOLDEN.read_text(), (
        "regenerate: actgen export --format btcpp ... (docs/tasks.md)"
    )


def test_the_export_is_btcpp_v4_with_a_model_of_every_skill_and_its_ports(library, tasks):
    root = etree.fromstring(export(library, tasks))
    assert root.tag == "root" and root.get("BTCPP_format") == "4" and root.get("main_tree_to_execute") == "assembly"
    model = root.find("TreeNodesModel")
    actions = {a.get("ID"): a for a in model.findall("Action")}
    assert set(actions) == {"pick_localized", "place", "localize_object", "pick"}
    pick = actions["pick"]
    assert [p.get("name") for p in pick.findall("input_port")] == [
        "order",
        "part",
        "targets",
        "approach",
        "grip",
        "depart",
    ]
    assert [p.get("name") for p in pick.findall("output_port")] == ["ok"]
    assert actions["localize_object"].find("input_port[@name='camera']").get("default") == "camera"
    tree = root.find("BehaviorTree")
    retry = tree.find("Sequence/RetryUntilSuccessful")
    assert retry.get("num_attempts") == "3" and retry[0].tag == "pick_localized" and retry[0].get("ok") == "{s1_ok}"
    parallel = tree.find("Sequence/Parallel")
    assert (parallel.get("success_count"), parallel.get("failure_count")) == ("2", "1")
    assert [c.tag for c in tree.find("Sequence/Fallback")] == ["pick_localized", "pick_localized"]


def test_export_then_import_gives_the_same_recipe(library, tasks, tmp_path):
    path = tmp_path / "tree.xml"
    path.write_bytes(export(library, tasks))
    document = parse_btcpp(str(path), skill_outputs(library))
    again = check_recipe(document, library)
    assert again.ok, again.diagnostics
    assert again.recipe == check_recipe(tasks, library).recipe


def test_the_cli_round_trip(tmp_path):
    xml, back = tmp_path / "tree.xml", tmp_path / "back.json"
    out = forked_cli.run(
        ["export", "--format", "btcpp", str(TASKS_RECIPE), "--out", str(xml)],
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr
    inp = forked_cli.run(["import", str(xml), "--out", str(back)], cwd=ROOT)
    assert inp.returncode == 0, inp.stderr
    assert json.loads(back.read_text()) == json.loads(TASKS_RECIPE.read_text())


def write(
    tmp_path,
    body: str,
    header: str = 'actgen_cell="iiwa_suction_cell" actgen_units=\'{"length":"m","orientation":"quaternion_wxyz"}\'',
):
    path = tmp_path / "t.xml"
    path.write_text(
        f'<?xml version="1.0"?>\n<root BTCPP_format="4" main_tree_to_execute="t">\n'
        f'<BehaviorTree ID="t" {header}>\n{body}\n</BehaviorTree>\n</root>\n'
    )
    return str(path)


PICK = '<pick_localized order="1" part="block/block_1|assembly" targets="block/block_1|assembly"/>'


@pytest.mark.parametrize(
    "body, line, element, text",
    [
        (f"<ReactiveSequence>{PICK}</ReactiveSequence>", 4, "<ReactiveSequence>", "not in the subset"),
        (
            f"<Sequence>\n<Sequence>\n<AlwaysSuccess/>{PICK}</Sequence></Sequence>",
            6,
            "<AlwaysSuccess>",
            "not in the subset",
        ),
        (
            f'<RetryUntilSuccessful num_attempts="-1">{PICK}</RetryUntilSuccessful>',
            4,
            "<RetryUntilSuccessful>",
            "num_attempts=-1",
        ),
        (
            f'<Parallel success_count="1" failure_count="1">{PICK}<Sequence>{PICK}</Sequence></Parallel>',
            4,
            "<Parallel>",
            "failure_count",
        ),
        (f"<Inverter>{PICK}{PICK}</Inverter>", 4, "<Inverter>", "takes 1"),
        ('<SubTree ID="t"/>', 4, "<SubTree>", "includes itself"),
    ],
)
def test_import_refuses_what_it_does_not_read_with_element_and_line(library, tmp_path, body, line, element, text):
    with pytest.raises(ModelError) as caught:
        parse_btcpp(write(tmp_path, body), skill_outputs(library))
    diagnostic = caught.value.diagnostics[0]
    assert diagnostic.location.line == line and diagnostic.element == element and text in diagnostic.message


def test_subtrees_are_inlined(library, tmp_path):
    path = tmp_path / "sub.xml"
    path.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="main">'
        '<BehaviorTree ID="main" actgen_cell="c" actgen_units=\'{"length":"m","orientation":"quaternion_wxyz"}\'>'
        '<Inverter><SubTree ID="pick_it"/></Inverter></BehaviorTree>'
        f'<BehaviorTree ID="pick_it">{PICK}</BehaviorTree></root>'
    )
    document = parse_btcpp(str(path), skill_outputs(library))
    assert document["tree"] == {"invert": {"skill": 1}} and document["skills"][0]["type"] == "pick_localized"


def test_entities_and_doctypes_are_refused_before_parsing(library, tmp_path):
    path = tmp_path / "bomb.xml"
    path.write_text(
        '<?xml version="1.0"?><!DOCTYPE root [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]>'
        '<root BTCPP_format="4"><BehaviorTree ID="t">&b;</BehaviorTree></root>'
    )
    with pytest.raises(ModelError, match="DOCTYPE and entity"):
        parse_btcpp(str(path), skill_outputs(library))
    path.write_text('<root BTCPP_format="4"><BehaviorTree ID="t"><Sequence></root>')
    with pytest.raises(ModelError, match="not well-formed"):
        parse_btcpp(str(path), skill_outputs(library))


def test_a_version_3_file_is_refused(library, tmp_path):
    path = tmp_path / "v3.xml"
    path.write_text(f'<root main_tree_to_execute="t"><BehaviorTree ID="t">{PICK}</BehaviorTree></root>')
    with pytest.raises(ModelError, match='BTCPP_format="4"'):
        parse_btcpp(str(path), skill_outputs(library))


def test_an_if_node_cannot_be_exported(library, tasks):
    tasks["tree"]["sequence"][3] = {"if": {"condition": {"succeeded": 4}, "then": {"skill": 5}}}
    with pytest.raises(Exception, match=r"\$\.tree\.sequence\[3\]\.if.*no BehaviorTree.CPP counterpart"):
        export(library, tasks)


def test_import_cli_refuses_an_invalid_recipe_and_writes_nothing(tmp_path):
    xml = write(tmp_path, '<place order="1" part="block/block_1|assembly" targets="block/block_1|assembly"/>')
    out = tmp_path / "r.json"
    proc = forked_cli.run(["import", xml, "--out", str(out)], cwd=ROOT)
    assert proc.returncode == 2 and not out.exists()
    assert "missing required parameter" in proc.stderr and "Traceback" not in proc.stderr


NOT_SERIES_PARALLEL = """
activity: crossing
layer: task
parameters:
  - {name: f, type: FeatureSet}
lanes: [task_controller]
nodes:
  - {id: start, kind: initial, lane: task_controller}
  - {id: f1, kind: fork, lane: task_controller}
  - {id: a, kind: call, lane: task_controller, behavior: localize_object, args: {features: $f}}
  - {id: b, kind: call, lane: task_controller, behavior: localize_object, args: {features: $f}}
  - {id: f2, kind: fork, lane: task_controller}
  - {id: c, kind: call, lane: task_controller, behavior: localize_object, args: {features: $f}}
  - {id: j1, kind: join, lane: task_controller}
  - {id: d, kind: call, lane: task_controller, behavior: localize_object, args: {features: $f}}
  - {id: j2, kind: join, lane: task_controller}
  - {id: done, kind: final, lane: task_controller}
flow:
  - [start, f1]
  - [f1, a, f2]
  - [f1, b, j1]
  - [f2, c, j2]
  - [f2, j1, d, j2]
  - [j2, done]
"""


def test_a_series_parallel_task_exports_and_a_crossing_one_is_refused_naming_its_nodes(tmp_path):
    cli = ["export", "--format", "btcpp"]
    xml = tmp_path / "assembly.xml"
    done = forked_cli.run([*cli, "activity_models", "--activity", "assembly", "--out", str(xml)], cwd=ROOT)
    assert done.returncode == 0, done.stderr
    tree = etree.fromstring(xml.read_bytes()).find("BehaviorTree/Sequence")
    assert [c.tag for c in tree] == ["pick_localized", "place"] * 3 and tree[0].get("grip") == "{grip}"
    task = tmp_path / "crossing.yaml"
    task.write_text(NOT_SERIES_PARALLEL)
    refused = forked_cli.run(
        [*cli, "activity_models", str(task), "--activity", "crossing", "--out", str(tmp_path / "x.xml")],
        cwd=ROOT,
    )
    assert refused.returncode == 2 and not (tmp_path / "x.xml").exists()
    assert "fork 'f2' end at different nodes (j1, j2)" in refused.stderr and "Traceback" not in refused.stderr
