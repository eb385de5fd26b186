"""Hostile and broken XMI: entities are refused, huge text nodes are a clear error, bad references are named."""

from __future__ import annotations

from actgen.errors import SourceLocation
from actgen.exporters.xmi import write_xmi
from actgen.library import Library
from actgen.loaders.xmi import load_xmi
from actgen.loaders.xmi_parse import MAX_XMI_BYTES
from actgen.model.elements import Activity, Edge, Layer, Node, NodeKind

HEAD = (
    '<uml:Model xmi:version="20131001" xmlns:xmi="http://www.omg.org/spec/XMI/20131001" '
    'xmlns:uml="http://www.eclipse.org/uml2/5.0.0/UML" xmi:id="m" name="m">'
)


def test_external_entity_is_refused_and_never_read(tmp_path, load_text):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-MARKER")
    text = (
        f'<?xml version="1.0"?>\n<!DOCTYPE m [<!ENTITY xxe SYSTEM "file://{secret}">]>\n'
        f'{HEAD}<packagedElement xmi:type="uml:Activity" xmi:id="a" name="&xxe;"/></uml:Model>'
    )
    result = load_text(text)
    assert result.activities == []
    assert [d.code for d in result.diagnostics] == ["xml-entities"]
    assert result.diagnostics[0].location.line == 2
    assert "TOP-SECRET-MARKER" not in repr(result)


def test_parameter_entities_are_refused(tmp_path, load_text):
    evil = tmp_path / "evil.dtd"
    evil.write_text('<!ENTITY leak "LEAKED-MARKER">')
    text = f'<?xml version="1.0"?><!DOCTYPE m [<!ENTITY % p SYSTEM "file://{evil}"> %p;]>{HEAD}</uml:Model>'
    result = load_text(text)
    assert [d.code for d in result.diagnostics] == ["xml-entities"] and "LEAKED-MARKER" not in repr(result)


def test_entity_bomb_ends_at_once(load_text):
    levels = ['<!ENTITY e0 "lollollollollollollollollollol">'] + [
        f'<!ENTITY e{i} "{f"&e{i - 1};" * 10}">' for i in range(1, 10)
    ]
    text = (
        f'<?xml version="1.0"?><!DOCTYPE m [{"".join(levels)}]>{HEAD}<packagedElement xmi:type="uml:Activity" '
        'xmi:id="a" name="&e9;"/></uml:Model>'
    )
    result = load_text(text)  # refused before any expansion (how fast: make bench, bench_xmi.py)
    assert [d.code for d in result.diagnostics] == ["xml-entities"] and result.activities == []


def test_a_50_mb_text_node_is_a_clear_error_quickly(load_text):
    body = b"x" * (50 * 1024 * 1024)
    data = (
        HEAD.encode()
        + b'<packagedElement xmi:type="uml:Activity" xmi:id="a" name="big"><ownedComment xmi:id="c"><body>'
        + body
        + b"</body></ownedComment></packagedElement></uml:Model>"
    )
    result = load_text(data)  # how fast: make bench (bench_xmi.py)
    assert result.activities == [] and result.diagnostics[0].code == "xml-syntax"
    assert "huge" in result.diagnostics[0].message.lower()


def test_files_over_the_limit_are_refused_unread(load_text):
    result = load_text(b" " * (MAX_XMI_BYTES + 1))
    assert [d.code for d in result.diagnostics] == ["file-too-large"]


def test_not_xml_and_not_uml(load_text):
    broken = load_text(f"{HEAD}\n<packagedElement xmi:type='uml:Activity'\n</uml:Model>")
    assert broken.diagnostics[0].code == "xml-syntax" and broken.diagnostics[0].location.line == 3
    other = load_text('<?xml version="1.0"?><svg xmlns="http://www.w3.org/2000/svg"/>')
    assert other.diagnostics[0].code == "not-uml" and "http://www.w3.org/2000/svg" in other.diagnostics[0].message


def test_broken_edge_references_name_the_id_and_the_edge(load_text):
    text = f"""{HEAD}
  <packagedElement xmi:type="uml:Activity" xmi:id="a" name="act">
    <node xmi:type="uml:InitialNode" xmi:id="i"/>
    <node xmi:type="uml:ActivityFinalNode" xmi:id="f"/>
    <edge xmi:type="uml:ControlFlow" xmi:id="e1" name="to nowhere" source="i" target="ghost"/>
    <edge xmi:type="uml:ControlFlow" xmi:id="e2" source="i" target="f"/>
    <node xmi:type="uml:CallBehaviorAction" xmi:id="c" name="caller" behavior="missing-activity"/>
  </packagedElement>
</uml:Model>"""
    result = load_text(text)
    broken = sorted((d.location.line, d.element, d.message) for d in result.diagnostics if d.code == "broken-reference")
    assert broken[0][:2] == (5, "to nowhere") and "'ghost'" in broken[0][2]
    assert broken[1][:2] == (7, "caller") and "'missing-activity'" in broken[1][2]
    assert [e.describe() for e in result.activities[0].edges if e.loc.xmi_id] == ["i -> f"]


def test_hostile_strings_survive_export_as_text(plain):
    nasty = "x\"/><script>alert(1)</script>&amp; ' ]]> \u00e9"
    activity = Activity(
        name="odd " + nasty,
        layer=Layer.PRIMITIVE,
        doc=nasty,
        nodes=(
            Node(id="s", kind=NodeKind.INITIAL, name=nasty),
            Node(id="a", kind=NodeKind.ACTION, op="noop", args={"text": nasty}, duration="n * 2"),
            Node(id="f", kind=NodeKind.FINAL),
        ),
        edges=(Edge(source="s", target="a", name=nasty), Edge(source="a", target="f", guard="'a' == \"<b>\"")),
        loc=SourceLocation("x"),
    )
    data = write_xmi([activity])
    assert b"<script>" not in data
    result = load_xmi("odd.uml", data)
    assert plain(result.activities[0]) == plain(activity)


def test_library_and_cli_report_bad_xmi_without_traceback(tmp_path, capsys):
    from actgen.cli import main

    path = tmp_path / "bad.uml"
    path.write_text(f'<?xml version="1.0"?><!DOCTYPE m [<!ENTITY a "b">]>{HEAD}</uml:Model>')
    library = Library.load(path)
    assert not library.ok and library.activities == {}
    assert main(["validate", str(path)]) == 2
    out = capsys.readouterr()
    assert "bad.uml:1:" in out.out and "Traceback" not in out.out + out.err


def test_entities_in_a_utf16_file_are_refused_too(load_text):
    text = (
        '<?xml version="1.0" encoding="UTF-16"?>\n<!DOCTYPE m [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>\n'
        f'{HEAD}<packagedElement xmi:type="uml:Activity" xmi:id="a" name="a"><ownedComment '
        'xmi:id="c"><body>&xxe;</body></ownedComment></packagedElement></uml:Model>'
    )
    result = load_text(text.encode("utf-16"))
    assert [d.code for d in result.diagnostics] == ["xml-entities"] and result.activities == []
