"""Where the XMI test inputs are (a uniquely named module: every test folder has a conftest).

``FIXTURES`` are files this project wrote for its tests (``tests/data/xmi``), in the dialects
of Papyrus / Eclipse UML2 3-5 and MagicDraw / Cameo; every clone has them. The real-tool corpus
(files exported by other projects' tools, which must not be copied into this repository) is read
only from the folder named by ``ACTGEN_XMI_CORPUS``; ``corpus_dir()`` is None without it.
"""

from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "xmi"
MODEL_SUFFIXES = (".uml", ".xmi", ".mdxml")
FIXTURE_FILES = sorted(p for p in FIXTURES.iterdir() if p.suffix in MODEL_SUFFIXES)

CORPUS_VARIABLE = "ACTGEN_XMI_CORPUS"
CORPUS_REASON = f"needs {CORPUS_VARIABLE} (the folder of the real-tool XMI corpus)"


def corpus_dir() -> Path | None:
    """The corpus folder the environment names, or None when the variable is unset or empty."""
    value = os.environ.get(CORPUS_VARIABLE, "").strip()
    return Path(value).expanduser().resolve() if value else None


def corpus_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.suffix in MODEL_SUFFIXES) if folder.is_dir() else []
