"""Before the robot targets fork, every target's ``prepare`` runs once in the parent (the workers
inherit its imports); a robot language's prepare imports its backend and parser, not its runtime."""

from __future__ import annotations

import os
import subprocess
import sys
from types import SimpleNamespace

from actgen.codegen import fanout

TARGETS = ["python", "krl", "rapid", "urscript"]


def test_every_target_is_prepared_in_the_parent_before_any_render():
    events: list[tuple[str, str, int]] = []

    class Fake:
        def __init__(self, target: str):
            self.target = target

        def render(self, check: bool = True) -> dict[str, str]:
            return {f"{self.target}.txt": ",".join(f"{e[0]}:{e[1]}" for e in events)}

    def prepare(target: str) -> None:
        events.append(("prepare", target, os.getpid()))

    config = SimpleNamespace(warnings=[])
    rendered = fanout.render_targets(TARGETS, Fake, config, True, fanout.PARALLEL_CASES, prepare)
    assert events == [("prepare", t, os.getpid()) for t in TARGETS]
    seen = ",".join(f"prepare:{t}" for t in TARGETS)
    assert all(files[f"{t}.txt"] == seen for t, files in rendered.items())  # workers forked after it


def test_a_run_that_does_not_fork_prepares_nothing():
    prepared: list[str] = []
    config = SimpleNamespace(warnings=[])
    fanout.render_targets(TARGETS, lambda t: SimpleNamespace(render=lambda check: {}), config, True, 1, prepared.append)
    assert prepared == []


def test_a_robot_language_prepares_its_backend_and_parser_but_not_its_runtime():
    code = (
        "import sys\nfrom actgen.languages import backends\nbackends()['urscript'].prepare()\n"
        "print(*(m in sys.modules for m in ('actgen.languages.urscript.backend', "
        "'actgen.languages.urscript.parser', 'lark', 'actgen.languages.urscript.runtime')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=os.environ)
    assert out.stdout.split() == ["True", "True", "True", "False"]
