"""The back-dash diagnostic's patch still fits the package it patches.

``benchmarks/diagnostics/keeper_back_dash.py`` rewrites a scratch copy of the
package by exact string replacement; if the skill code it targets changes,
the diagnostic must fail loudly rather than measure something else.  This
checks the patch against the current source (without compiling the copy).
"""

import ast
import importlib.util
import shutil
from pathlib import Path

import pytest

import intertask

ROOT = Path(__file__).resolve().parents[1]


def _load():
    spec = importlib.util.spec_from_file_location("keeper_back_dash", ROOT / "benchmarks" / "diagnostics" / "keeper_back_dash.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture
def scratch(tmp_path):
    """The diagnostic module and an unpatched copy of the installed package."""
    pkg = tmp_path / "intertask"
    shutil.copytree(Path(intertask.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    return _load(), pkg


def test_patch_applies_and_tags_every_path(scratch):
    mod, pkg = scratch
    mod.patch(pkg, (2.0,))
    skills = (pkg / "envs" / "keepaway" / "skills.py").read_text()
    core = (pkg / "envs" / "keepaway" / "core.py").read_text()
    physics = (pkg / "sim" / "physics.py").read_text()
    for text in (skills, core, physics):
        ast.parse(text)
    # each path's dashes leave the skills with the path's mark
    assert skills.count("return kind, val, 1.0") == 1  # intercept
    assert skills.count("dash1_pw, 2.0") == 3 and skills.count("bpw, 2.0") == 1  # close
    assert skills.count("return k_, v_, 3.0") == 2  # getopen
    assert skills.count("(4.0 if c_kind == CMD_DASH else 0.0)") == 2  # collide
    assert sorted(mod.TAGS.values()) == [1.0, 2.0, 3.0, 4.0]
    assert "S.cmd_v2[b, i] in (2.0,)" in core
    assert "def dash(p, w, b, i, power, direction, v9_rule=False):" in physics
    assert "if p.omni_dash and not v9_rule:" in physics
    # the installed package itself is untouched
    assert "v9_rule" not in (Path(intertask.__file__).parent / "sim" / "physics.py").read_text()


def test_patch_refuses_code_it_does_not_recognise(scratch):
    mod, pkg = scratch
    skills = pkg / "envs" / "keepaway" / "skills.py"
    skills.write_text(skills.read_text().replace("return CMD_DASH, bpw, 0.0", "return CMD_DASH, bpw + 0.0, 0.0"))
    with pytest.raises(SystemExit, match="bpw"):
        mod.patch(pkg, (2.0,))
