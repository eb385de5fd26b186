"""Every output is written whole or not at all, with the user's umask, never through a symbolic
link out of the output folder (actgen.atomic); ``convert`` never overwrites its own input."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

import pytest

import actgen.atomic
import background
from actgen.atomic import OutputError, StagedTree, write_file
from actgen.cli import main
from one_process import Ran, run_in_one_process

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
CELL = MODELS / "cells" / "iiwa_cell.yaml"
CAD = MODELS / "cad"
GENERATE = ["generate", str(MODELS), "--target", "all", "--cell", str(CELL), "--out"]


def modes(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): stat.S_IMODE(p.lstat().st_mode) for p in sorted(folder.rglob("*"))}


def every_writer(tmp: Path) -> dict[str, list[str]]:
    """One command line per kind of output actgen writes."""
    return {
        "generate": [*GENERATE, str(tmp / "gen")],
        "diagram": ["diagram", str(MODELS), "--activity", "pick", "--out", str(tmp / "pick.svg")],
        "diagram --all": ["diagram", str(MODELS), "--all", "--layer", "skill", "--out", str(tmp / "diagrams")],
        "gantt": [
            "simulate",
            str(MODELS),
            "--activity",
            "assembly",
            "--sample-inputs",
            "--devices",
            "nominal",
            "--gantt",
            str(tmp / "g.png"),
        ],
        "pnml": ["export", str(MODELS), "--activity", "pick", "--out", str(tmp / "new" / "pick.pnml")],
        "convert": ["convert", str(MODELS / "skills" / "pick.yaml"), "--to", "xmi", "--out", str(tmp / "pick.uml")],
        "recipe schema": ["recipe", "schema", "--out", str(tmp / "schema.json")],
        "recipe make": ["recipe", "make", str(MODELS / "sessions" / "assembly.yaml"), "--out", str(tmp / "r.json")],
        "step": [
            "cad",
            "annotate",
            str(CAD / "assembly.step"),
            "--task",
            str(MODELS / "tasks" / "assembly.yaml"),
            "--session",
            str(CAD / "assembly.session.yaml"),
            "--out",
            str(tmp / "a.step"),
        ],
        "cad view": ["cad", "view", str(CAD / "assembly.annotated.step"), "--out", str(tmp / "view.svg")],
        "run --record": [
            "run",
            str(MODELS / "recipes" / "assembly.json"),
            "--cell",
            str(CELL),
            "--record",
            str(tmp / "rec"),
        ],
    }


WRITERS = list(every_writer(Path("/x")))


@background.job("umask_writers")
def _umask_writers(base: Path) -> dict[str, tuple[Path, Ran]]:
    """Every writer's command, each into a folder of its own, in one child process under umask 022
    (a process of its own: the CAD writers load OpenCascade; in the background lane,
    tests/background.py); ``run --record`` is the session's recorded pybullet run
    (tests/conftest.py, also under umask 022, with --html as well)."""
    here = [writer for writer in WRITERS if writer != "run --record"]
    folders = {writer: base / f"w{index}" for index, writer in enumerate(here)}
    for folder in folders.values():
        folder.mkdir()
    commands = [(every_writer(folders[writer])[writer], ROOT) for writer in here]
    ran = run_in_one_process(commands, base / "runner", umask=0o022)
    found = {writer: (folders[writer], done) for writer, done in zip(here, ran)}
    folder, done = background.result("recorded_assembly_run", None)
    found["run --record"] = (folder, Ran(done.returncode, done.stdout, done.stderr))
    return found


@pytest.fixture(scope="module")
def umask_writers(tmp_path_factory, recorded_assembly_run) -> dict[str, tuple[Path, Ran]]:
    return background.result("umask_writers", tmp_path_factory)


@pytest.fixture(scope="module")
def written(umask_writers) -> dict[str, tuple[Path, Ran]]:
    return umask_writers


@pytest.mark.parametrize("writer", WRITERS)
def test_every_output_gets_the_users_umask(writer, written):
    tmp_path, done = written[writer]
    assert done.returncode == 0, done.stderr
    found = modes(tmp_path)
    assert found, "the command wrote nothing"
    for name, mode in found.items():
        expected = 0o755 if (tmp_path / name).is_dir() else 0o644
        assert mode == expected, f"{name}: mode {mode:o}, expected {expected:o} under umask 022"
    assert not [n for n in found if Path(n).name.startswith(".")], "a temporary file or folder was left behind"


def test_write_file_follows_the_umask_not_a_fixed_mode(tmp_path):
    old = os.umask(0o077)
    try:
        write_file(tmp_path / "private.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "private.txt").stat().st_mode) == 0o600


class _FullDisk:
    """``open`` for actgen.atomic whose files accept ``allowed`` writes, then report a full disk."""

    def __init__(self, allowed: int):
        self.allowed = allowed

    def __call__(self, *args, **kwargs):
        stream = open(*args, **kwargs)  # noqa: SIM115 - handed to the caller
        outer = self

        class Stream:
            def __enter__(self):
                return self

            def __exit__(self, *exc):
                stream.close()

            def write(self, data):
                if outer.allowed <= 0:
                    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
                outer.allowed -= 1
                return stream.write(data)

        return Stream()


def test_generate_on_a_full_disk_leaves_no_files(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(actgen.atomic, "open", _FullDisk(allowed=3), raising=False)
    assert main([*GENERATE, str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "no space left on the device" in err and str(tmp_path / "out") in err
    assert list(tmp_path.iterdir()) == []


def test_generate_interrupted_leaves_no_files_in_an_existing_folder(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    calls = []
    real_write = StagedTree.write

    def interrupted(self, relative, data):
        calls.append(relative)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real_write(self, relative, data)

    monkeypatch.setattr(StagedTree, "write", interrupted)
    assert main([*GENERATE, str(out)]) == 130
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]


def test_a_failed_rename_restores_the_previous_generation(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    assert main([*GENERATE, str(out)]) == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    for path in before:
        path.write_bytes(b"previous " + path.name.encode())
    before = {p: p.read_bytes() for p in before}
    renames = []
    real_rename = os.rename

    def failing_rename(source, target):
        renames.append(target)
        if len(renames) == 7:  # in the middle of moving the new files into place
            raise OSError(errno.EIO, os.strerror(errno.EIO), str(target))
        return real_rename(source, target)

    monkeypatch.setattr(actgen.atomic.os, "rename", failing_rename)
    assert main([*GENERATE, str(out)]) == 2
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert not [p for p in out.rglob(".*")], "the staging folder was left behind"


def test_diagram_all_and_run_record_leave_nothing_when_a_picture_fails(tmp_path, monkeypatch, capsys):
    from matplotlib.figure import Figure

    real = Figure.savefig
    count = []

    def failing(self, *args, **kwargs):
        count.append(1)
        if len(count) == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", failing)
    assert main(["diagram", str(MODELS), "--all", "--out", str(tmp_path / "d")]) == 2
    assert "no space left" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    import matplotlib.image

    real_imsave = matplotlib.image.imsave
    pictures = []

    def failing_imsave(*args, **kwargs):
        pictures.append(1)
        if len(pictures) == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_imsave(*args, **kwargs)

    monkeypatch.setattr(matplotlib.image, "imsave", failing_imsave)
    code = main(
        ["run", str(MODELS / "recipes" / "assembly.json"), "--cell", str(CELL), "--record", str(tmp_path / "rec")]
    )
    assert code == 2 and len(pictures) == 3
    assert list(tmp_path.iterdir()) == []


def test_a_file_where_a_folder_is_needed_is_refused_before_anything_is_written(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "krl").write_text("in the way")
    assert main([*GENERATE, str(out)]) == 2
    assert f"{out / 'krl'}: is a file where a folder is needed" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["krl"]


def test_symlinks_out_of_the_output_folder_are_refused(tmp_path, capsys):
    out, outside = tmp_path / "out", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    (out / "krl").symlink_to(outside)
    assert main([*GENERATE, str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{out / 'krl'}: is a symbolic link that leads out of the output folder" in err
    assert list(outside.iterdir()) == [] and sorted(p.name for p in out.iterdir()) == ["krl"]
    (out / "krl").unlink()
    (out / "krl").mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("unrelated")
    (out / "krl" / "actgen_selector.src").symlink_to(victim)
    assert main([*GENERATE, str(out)]) == 2
    assert "actgen_selector.src: is a symbolic link that leads out" in capsys.readouterr().err
    assert victim.read_text() == "unrelated"


def test_a_symlink_inside_the_output_folder_is_replaced_not_followed(tmp_path):
    out = tmp_path / "out"
    (out / "real").mkdir(parents=True)
    (out / "real" / "a.txt").write_text("old")
    (out / "link.txt").symlink_to(out / "real" / "a.txt")
    tree = StagedTree(out)
    tree.write("link.txt", "new")
    tree.commit()
    assert (out / "link.txt").read_text() == "new" and not (out / "link.txt").is_symlink()
    assert (out / "real" / "a.txt").read_text() == "old"


def test_staged_names_cannot_leave_the_folder(tmp_path):
    tree = StagedTree(tmp_path / "out")
    with pytest.raises(OutputError, match="would leave"):
        tree.path("../escape.txt")
    tree.discard()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("given", ["file", "folder"])
def test_convert_refuses_to_overwrite_its_input(given, tmp_path, capsys):
    source = tmp_path / "pick.yaml"
    source.write_bytes((MODELS / "skills" / "pick.yaml").read_bytes())
    before = source.read_bytes()
    inputs = str(source) if given == "file" else str(tmp_path)
    assert main(["convert", inputs, "--to", "xmi", "--out", str(source)]) == 2
    assert "converting would overwrite it" in capsys.readouterr().err
    assert source.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["pick.yaml"]


@pytest.mark.parametrize(
    "argv",
    [
        ["convert", str(MODELS / "skills" / "pick.yaml"), "--to", "xmi", "--out", "{tmp}/pick.uml"],
        ["recipe", "make", str(MODELS / "sessions" / "assembly.yaml"), "--out", "{tmp}/r.json"],
        ["recipe", "schema", "--out", "{tmp}/schema.json"],
        ["export", str(MODELS), "--activity", "pick", "--out", "{tmp}/pick.pnml"],
    ],
)
def test_a_full_disk_names_the_output_and_leaves_nothing(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(actgen.atomic, "open", _FullDisk(allowed=0), raising=False)
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path}/" in err and "no space left on the device" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
