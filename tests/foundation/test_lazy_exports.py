"""The lazy package attributes of ``recipe`` and ``robotcode`` (actgen.lazy)."""

from __future__ import annotations

import subprocess
import sys

import pytest

import actgen.recipe


def test_an_unknown_name_is_an_attribute_error_naming_the_package():
    with pytest.raises(AttributeError, match="'actgen.recipe' has no attribute 'no_such_name'"):
        actgen.recipe.no_such_name  # noqa: B018


def test_a_name_imports_its_module_on_first_use_only():
    code = (
        "import sys, actgen.robotcode as rc\n"
        "assert 'actgen.robotcode.device' not in sys.modules\n"
        "bridge = rc.RobotBridge\n"
        "assert 'actgen.robotcode.device' in sys.modules and rc.__dict__['RobotBridge'] is bridge\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
