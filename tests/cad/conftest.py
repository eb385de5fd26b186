"""Fixtures of the CAD tests; the helpers they use live in ``cad_helpers``."""

from __future__ import annotations

from typing import Any

import pytest
from cad_helpers import CAD, SESSION, TASK, batch, cli, script


@pytest.fixture(scope="session")
def demo(tmp_path_factory) -> dict[str, Any]:
    """The CAD route on the demo in one batch: make the STEP file, list it, annotate it in each
    style, read each back, derive the recipe from two styles, draw the picture (and the shipped
    annotated file's as SVG, whose texts test_cad_view_legend reads)."""
    out = tmp_path_factory.mktemp("cad_demo")
    files: dict[str, Any] = {
        "dir": out,
        "assembly": out / "assembly.step",
        "picture": out / "view.png",
        "svg": out / "view.svg",
    }
    styles = ("metadata", "dimension", "both")
    files.update({style: out / f"annotated_{style}.step" for style in styles})
    files.update({f"recipe_{style}": out / f"recipe_{style}.json" for style in styles[:2]})
    jobs = {
        "make": script(CAD / "make_assembly.py", files["assembly"]),
        "parts": cli("cad", "parts", files["assembly"], "--json"),
        "parts_text": cli("cad", "parts", files["assembly"]),
        **{
            f"annotate_{s}": cli(
                "cad",
                "annotate",
                files["assembly"],
                "--task",
                TASK,
                "--session",
                SESSION,
                "--style",
                s,
                "--out",
                files[s],
            )
            for s in styles
        },
        **{f"skills_{s}": cli("cad", "skills", files[s], "--json") for s in styles},
        "parts_annotated": cli("cad", "parts", files["both"], "--json"),
        **{
            f"recipe_{s}": cli("recipe", "make", SESSION, "--step", files[s], "--out", files[f"recipe_{s}"])
            for s in styles[:2]
        },
        "view": cli("cad", "view", files["metadata"], "--session", SESSION, "--out", files["picture"]),
        "view_svg": cli("cad", "view", CAD / "assembly.annotated.step", "--session", SESSION, "--out", files["svg"]),
    }
    results = dict(zip(jobs, batch(list(jobs.values()))))
    assert results["make"].returncode == 0, results["make"].stderr or results["make"].error
    files["runs"] = results
    return files
