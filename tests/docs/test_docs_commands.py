"""The commands and snippets of README.md and docs/*.md run as written (rules: docs/contributing.md).

Every ``actgen ...`` line of a fenced block is run from a scratch copy of the repository's
``activity_models/``, ``generated/`` and ``tests/data/xmi/`` (so outputs land there, never in the clone), in document
order; after a ``$ actgen ...`` line the lines up to the next ``$`` are output that must appear.
The one documented command the suite already runs as written (the demo's recorded pybullet run,
``recorded_assembly_run``) takes that run's outcome instead of simulating it again.
Blocks fenced as ``synopsis`` are usage summaries: each names real commands and options.
``python runnable`` blocks are executed. A block with a ``# needs: robot|network`` line is not
run (it needs hardware or a network the tests do not have).
"""

from __future__ import annotations

import argparse
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

import background
from actgen.cli import COMMANDS, build_parser
from one_process import Ran, run_in_one_process

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```([^\n]*)\n(.*?)^```", re.S | re.M)
NEEDS = re.compile(r"^\s*#\s*needs:\s*(\w+)", re.M)
KNOWN_NEEDS = {"robot", "network"}
COMMAND = re.compile(r"^\s*(\$ )?actgen(\s|$)")


@dataclass
class Block:
    document: Path
    line: int
    info: str
    text: str
    commands: list[tuple[int, str, list[str]]] = field(default_factory=list)  # line, command, expected output

    @property
    def where(self) -> str:
        return f"{self.document.relative_to(ROOT)}:{self.line}"


def _commands(block: Block) -> None:
    """The block's ``actgen`` lines (``\\`` continues a line), each with the output shown after it."""
    lines = block.text.splitlines()
    index = 0
    while index < len(lines):
        line = lines[index]
        start = index
        if not COMMAND.match(line):
            if block.info == "synopsis" and line.startswith(" ") and block.commands:  # a synopsis line goes on
                number, command, expected = block.commands[-1]
                block.commands[-1] = (number, f"{command} {line.strip()}", expected)
            index += 1
            continue
        prompt = line.lstrip().startswith("$ ")
        command = line.strip().removeprefix("$ ")
        while command.endswith("\\") and index + 1 < len(lines):
            index += 1
            command = command[:-1] + " " + lines[index].strip()
        index += 1
        expected = []
        while prompt and index < len(lines) and not lines[index].lstrip().startswith("$"):
            if lines[index].strip():
                expected.append(lines[index].strip())
            index += 1
        block.commands.append((block.line + 1 + start, command, expected))


def blocks() -> list[Block]:
    found = []
    for document in DOCUMENTS:
        text = document.read_text(encoding="utf-8")
        for match in FENCE.finditer(text):
            block = Block(document, text[: match.start()].count("\n") + 1, match.group(1).strip(), match.group(2))
            _commands(block)
            found.append(block)
    return found


BLOCKS = blocks()
RUN = [
    b
    for b in BLOCKS
    if b.commands and b.info not in ("synopsis",) and not b.info.startswith("python") and not NEEDS.search(b.text)
]
SYNOPSES = [b for b in BLOCKS if b.info == "synopsis"]
SNIPPETS = [b for b in BLOCKS if b.info.split()[:2] == ["python", "runnable"]]


def _scratch(folder: Path) -> Path:
    """A user's clone as far as the docs' commands see it: the models, the generated code and the
    test fixtures the docs show (tests/data/xmi)."""
    for name in ("activity_models", "generated", "tests/data/xmi", "tests/verify/data"):
        shutil.copytree(ROOT / name, folder / name)
    return folder


RECORD_EXTRAS = ("--json", "--html")  # what recorded_assembly_run adds for its readers


def _already_run(
    words: list[str], expected: list[str], recorded: tuple[Path, subprocess.CompletedProcess]
) -> Ran | None:
    """The outcome of a documented command the suite runs anyway: the demo recipe in the pybullet
    cell with ``--record`` is ``recorded_assembly_run`` (tests/conftest.py), the same command line
    with ``--json --html FILE`` added for its readers (paths from the clone's root), so it is not
    simulated a second time. Any other command, or a documented output to check, is not served."""
    _, done = recorded
    given = [str(word).removeprefix(f"{ROOT}/") for word in done.args[3:]]  # after ``python -m actgen``
    if expected or "--record" not in words or "--record" not in given:
        return None
    at = given.index("--record")
    if words[:-1] != given[:at] + ["--record"] or [given[at + 2], given[at + 3]] != list(RECORD_EXTRAS):
        return None
    assert len(given) == at + 5, given  # nothing else was added
    return Ran(done.returncode, done.stdout, done.stderr)


@background.job("documented_runs")
def _documented_runs(folder: Path) -> tuple[Path, dict[tuple[str, int], Ran]]:
    """The scratch clone and every documented command's outcome, by (block, line): all of them in
    document order in one child process (tests/one_process.py) rather than one interpreter each,
    which paid the imports and the library load 31 times; the commands still run as ``actgen``
    runs them, except the one the suite has already run as written (``_already_run``). In the
    background lane (tests/background.py), after the recorded run."""
    scratch = _scratch(folder / "scratch")
    recorded = background.result("recorded_assembly_run", None)
    commands = [
        (block, line, shlex.split(command, comments=True), expected)
        for block in RUN
        for line, command, expected in block.commands
    ]
    served = {(b.where, line): _already_run(w[1:], e, recorded) for b, line, w, e in commands}
    left = [(block, line, words) for block, line, words, _ in commands if served[block.where, line] is None]
    outcomes = run_in_one_process([(words[1:], scratch) for _, _, words in left], folder / "runner")
    return scratch, {**served, **{(block.where, line): done for (block, line, _), done in zip(left, outcomes)}}


@pytest.fixture(scope="module")
def documented_runs(tmp_path_factory, recorded_assembly_run) -> tuple[Path, dict[tuple[str, int], Ran]]:
    return background.result("documented_runs", tmp_path_factory)


@pytest.fixture(scope="module")
def scratch(documented_runs) -> Path:
    """The scratch clone the documented commands ran in (the snippets run there after them)."""
    return documented_runs[0]


@pytest.fixture(scope="module")
def ran(documented_runs) -> dict[tuple[str, int], Ran]:
    return documented_runs[1]


@pytest.mark.parametrize("block", RUN, ids=[b.where for b in RUN])
def test_documented_commands_run_as_written(block: Block, ran: dict[tuple[str, int], Ran]):
    for line, command, expected in block.commands:
        done = ran[block.where, line]
        where = f"{block.document.relative_to(ROOT)}:{line}: {command}"
        assert done.returncode == 0, f"{where}\nexit {done.returncode}\n{done.stdout[-1500:]}{done.stderr[-1500:]}"
        shown = {text.strip() for text in done.stdout.splitlines()}
        missing = [text for text in expected if text not in shown]
        assert not missing, (
            f"{where}: the documented output {missing} is not what the command prints:\n{done.stdout[-1500:]}"
        )


def _parser_of(words: list[str]) -> tuple[argparse.ArgumentParser, list[str]]:
    """The (sub-)command parser a synopsis line names, and the words that named it."""
    parser = build_parser(words[0])
    path = []
    for word in words:
        sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)  # noqa: SLF001
        if sub is None or word not in sub.choices:
            break
        parser, path = sub.choices[word], [*path, word]
    return parser, path


@pytest.mark.parametrize("block", SYNOPSES, ids=[b.where for b in SYNOPSES])
def test_synopses_name_real_commands_and_options(block: Block):
    assert block.commands, f"{block.where}: a synopsis block without actgen lines"
    for line, command, _ in block.commands:
        words = command.split()[1:]
        assert words and words[0] in COMMANDS, f"{block.document.name}:{line}: no command {words[:1]}"
        parser, _ = _parser_of(words)
        options = set(parser._option_string_actions)  # noqa: SLF001
        named = {w.strip("[]|.,()").split("=")[0] for w in words if w.lstrip("[(|").startswith("--")}
        named = {re.sub(r"[^\w-].*$", "", w.lstrip("[(|")) for w in named}
        unknown = sorted(n for n in named if n not in options)
        assert not unknown, f"{block.document.name}:{line}: {' '.join(words[:2])} has no option {', '.join(unknown)}"


def test_the_readme_synopsis_lists_every_command_and_sub_command():
    listed = {
        tuple(command.split()[1:3]) for b in SYNOPSES if b.document.name == "README.md" for _, command, _ in b.commands
    }
    for command in COMMANDS:
        parser, _ = _parser_of([command])
        sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)  # noqa: SLF001
        names = [(command, name) for name in sub.choices] if sub else [(command,)]
        missing = [" ".join(n) for n in names if not any(entry[: len(n)] == n for entry in listed)]
        assert not missing, f"README.md's command list lacks: {', '.join(missing)}"


@pytest.mark.parametrize("block", SNIPPETS, ids=[b.where for b in SNIPPETS])
def test_runnable_python_snippets_run(block: Block, scratch: Path, tmp_path: Path):
    script = tmp_path / "snippet.py"
    script.write_text(block.text, encoding="utf-8")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=scratch, timeout=300)
    assert done.returncode == 0, f"{block.where}\n{done.stderr[-2000:]}"


def test_every_block_with_a_command_is_run_checked_or_marked():
    """An ``actgen`` line is either run, a synopsis, in a ``python`` block, or in a block that says
    what it needs; the marker names a known need; and the docs never spell the venv path (the
    README says once how to get ``actgen`` on the PATH)."""
    for block in BLOCKS:
        needs = NEEDS.findall(block.text)
        assert set(needs) <= KNOWN_NEEDS, f"{block.where}: unknown '# needs:' {needs}; known: {sorted(KNOWN_NEEDS)}"
    assert RUN and SNIPPETS and SYNOPSES
    spelled = [d.name for d in DOCUMENTS if ".venv/bin/actgen" in d.read_text(encoding="utf-8")]
    assert spelled == ["README.md"], spelled
    assert (ROOT / "README.md").read_text(encoding="utf-8").count(".venv/bin/actgen") == 1
