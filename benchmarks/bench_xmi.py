"""XMI loading speed: a generated Papyrus-style file of 100,000 nodes (about 20 MB).

Goal (issue 5): load it in under 5 s. Two more ``GOAL`` lines (goals.py): hostile XMI ends at once, an
entity bomb refused in < 1 s and a 50 MB text node refused in < 10 s (once timed tests in
tests/xmi/test_xmi_security.py, which keep asserting the refusals). Printed: file size, load time (wall and CPU, best of 3),
the goal ratio, export time, and for reference the same model at a fifth of the size loaded from
XMI and from YAML (the YAML loader refuses files over 8 MB, so the full model cannot be used). Run:
    .venv/bin/python benchmarks/bench_xmi.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from actgen.exporters.xmi import write_xmi
from actgen.exporters.yaml import write_yaml
from actgen.loaders.xmi import load_xmi
from actgen.loaders.yaml_loader import load_yaml
from actgen.model.wellformed import check_activity

sys.path.insert(0, str(Path(__file__).resolve().parent))
from goals import goal, seconds  # noqa: E402  (this folder is not a package)

GOAL_SECONDS = 5.0
NODES = 100_000
LANES = ("task_controller", "robot", "vision")


def generate(nodes: int = NODES) -> bytes:
    """One activity: an initial node, a chain of opaque actions spread over three partitions
    (every tenth action a value action feeding the next action's input pin), a final node."""
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>\n<uml:Model xmi:version="20131001" xmlns:xmi="http://www.omg.org/spec/XMI/20131001" '
        'xmlns:uml="http://www.eclipse.org/uml2/5.0.0/UML" xmi:id="m" name="bench">\n'
        ' <packagedElement xmi:type="uml:Activity" xmi:id="A" name="big">\n'
    ]
    actions = nodes - 2
    members: dict[str, list[str]] = {lane: [] for lane in LANES}
    out.append('  <node xmi:type="uml:InitialNode" xmi:id="n0" outgoing="e0"/>\n')
    for i in range(1, actions + 1):
        lane = LANES[i % 3]
        members[lane].append(f"n{i}")
        if i % 10 == 0:
            out.append(
                f'  <node xmi:type="uml:ValueSpecificationAction" xmi:id="n{i}" inPartition="p{i % 3}" incoming="e{i - 1}" outgoing="e{i}">'
                f'<value xmi:type="uml:LiteralInteger" xmi:id="v{i}" value="{i}"/><result xmi:id="r{i}" name="result" outgoing="o{i}"/></node>\n'
            )
        elif i % 10 == 1 and i > 1:
            out.append(
                f'  <node xmi:type="uml:OpaqueAction" xmi:id="n{i}" inPartition="p{i % 3}" incoming="e{i - 1} o{i - 1}" outgoing="e{i}">'
                f'<inputValue xmi:type="uml:InputPin" xmi:id="i{i}" name="x" incoming="o{i - 1}"/></node>\n'
            )
        else:
            out.append(f'  <node xmi:type="uml:OpaqueAction" xmi:id="n{i}" inPartition="p{i % 3}" incoming="e{i - 1}" outgoing="e{i}"/>\n')
    out.append(f'  <node xmi:type="uml:ActivityFinalNode" xmi:id="n{actions + 1}" name="done" incoming="e{actions}"/>\n')
    for i in range(actions + 1):
        out.append(f'  <edge xmi:type="uml:ControlFlow" xmi:id="e{i}" source="n{i}" target="n{i + 1}"/>\n')
        if i % 10 == 0 and 0 < i < actions:
            out.append(f'  <edge xmi:type="uml:ObjectFlow" xmi:id="o{i}" source="r{i}" target="i{i + 1}"/>\n')
    for index, lane in enumerate(LANES):
        out.append(f'  <group xmi:type="uml:ActivityPartition" xmi:id="p{(index + 1) % 3}" name="{LANES[(index + 1) % 3]}" node="{" ".join(members[LANES[(index + 1) % 3]])}"/>\n')
    out.append(" </packagedElement>\n</uml:Model>\n")
    return "".join(out).encode()


def timed(fn, *args):
    """(value, wall seconds, CPU seconds of this process)."""
    wall, cpu = time.perf_counter(), time.process_time()
    value = fn(*args)
    return value, time.perf_counter() - wall, time.process_time() - cpu


def main() -> None:
    data = generate()
    runs = [timed(load_xmi, "bench.uml", data) for _ in range(3)]
    result = runs[0][0]
    activity = result.activities[0]
    assert len(activity.nodes) == NODES and not result.diagnostics, result.diagnostics[:3]
    best_wall = min(r[1] for r in runs)
    best_cpu = min(r[2] for r in runs)
    _, check_s, _ = timed(check_activity, activity)
    exported, export_s, _ = timed(write_xmi, [activity])
    print(f"generated XMI: {len(data) / 1e6:.1f} MB, {len(activity.nodes)} nodes, {len(activity.edges)} edges")
    print(f"load_xmi (best of 3): {best_wall:5.2f} s wall, {best_cpu:5.2f} s CPU; goal < {GOAL_SECONDS:.1f} s; "
          f"goal/measured = {GOAL_SECONDS / best_wall:.1f}x wall, {GOAL_SECONDS / best_cpu:.1f}x CPU "
          f"(all runs wall: {', '.join(f'{r[1]:.2f}' for r in runs)})")
    print(f"write_xmi:            {export_s:5.2f} s wall ({len(exported) / 1e6:.1f} MB written)")
    print(f"check_activity:       {check_s:5.2f} s wall (the foundation's well-formedness checks, for scale)")
    small = generate(NODES // 5)
    small_activity = load_xmi("small.uml", small).activities[0]
    yaml_data = write_yaml([small_activity])
    _, xmi_s, _ = timed(load_xmi, "small.uml", small)
    loaded, yaml_s, _ = timed(load_yaml, "small.yaml", yaml_data)
    assert not loaded.diagnostics, loaded.diagnostics[:3]
    print(f"reference, {NODES // 5} nodes: load_xmi {xmi_s:.2f} s ({len(small) / 1e6:.1f} MB) vs load_yaml {yaml_s:.2f} s "
          f"({len(yaml_data) / 1e6:.1f} MB); XMI/YAML = {xmi_s / yaml_s:.2f}")


HEAD = (
    '<uml:Model xmi:version="20131001" xmlns:xmi="http://www.omg.org/spec/XMI/20131001" '
    'xmlns:uml="http://www.eclipse.org/uml2/5.0.0/UML" xmi:id="m" name="m">'
)


def entity_bomb() -> bytes:
    """A billion-laughs document: nine levels of ten references each (10^9 'lol's expanded)."""
    levels = ['<!ENTITY e0 "lollollollollollollollollollol">'] + [
        f'<!ENTITY e{i} "{f"&e{i - 1};" * 10}">' for i in range(1, 10)
    ]
    return (f'<?xml version="1.0"?><!DOCTYPE m [{"".join(levels)}]>{HEAD}<packagedElement xmi:type="uml:Activity" '
            'xmi:id="a" name="&e9;"/></uml:Model>').encode()


def huge_text_node(megabytes: int = 50) -> bytes:
    """One comment body of ``megabytes`` MB: over the XML parser's text-node limit."""
    return (HEAD.encode() + b'<packagedElement xmi:type="uml:Activity" xmi:id="a" name="big"><ownedComment xmi:id="c">'
            b"<body>" + b"x" * (megabytes * 1024 * 1024) + b"</body></ownedComment></packagedElement></uml:Model>")


def hostile_goals() -> None:
    """The refusals, each against a floor of the same run: the bomb against loading the same
    document without its DOCTYPE (the fixed cost of a load), the big text node against one pass
    over its bytes (``bytes.count``: what any reader of the file pays)."""
    bomb = entity_bomb()
    plain = bomb[bomb.index(b"]>") + 2:].replace(b"&e9;", b"lol")
    result, bomb_s, _ = min((timed(load_xmi, "bomb.uml", bomb) for _ in range(3)), key=lambda r: r[1])
    assert [d.code for d in result.diagnostics] == ["xml-entities"], result.diagnostics
    floor_s = min(timed(load_xmi, "plain.uml", plain)[1] for _ in range(3))
    goal("xmi entity bomb refused (xml-entities)", f"{bomb_s * 1000:.3f} ms", f"{floor_s * 1000:.3f} ms (the same model, no DOCTYPE)",
         bomb_s / floor_s, "< 1 s", bomb_s < 1.0)
    big = huge_text_node()
    result, big_s, _ = timed(load_xmi, "big.uml", big)
    assert result.diagnostics and result.diagnostics[0].code == "xml-syntax", result.diagnostics[:1]
    _, scan_s, _ = timed(big.count, b"<")
    goal("xmi 50 MB text node refused (xml-syntax, huge)", seconds(big_s), f"{seconds(scan_s)} (one pass over the bytes)",
         big_s / scan_s, "< 10 s", big_s < 10.0)


if __name__ == "__main__":
    main()
    hostile_goals()
