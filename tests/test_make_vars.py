"""``make`` passes its variables as data (issue 23 item 2): TLE, SAT, NORAD and FAST reach
``book/build.py``, ``book/pdf.py`` and JupyterLab as environment variables, verbatim, for
values that a shell or make would read as code (quotes, ``;``, backquotes, ``$(...)``,
``$$``, ``$name``, spaces, a newline).

Most cases run the Makefile's recipes with ``BIN`` pointing at a folder of stand-ins for
``python`` and ``jupyter`` that write the environment they were given to a file, so no book is
built; one case runs the real ``book/build.py``, which refuses a TLE file that does not exist
in one message naming the value as typed.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAKE = shutil.which("make")
pytestmark = pytest.mark.skipif(MAKE is None, reason="no make on PATH")

HOSTILE = [
    '"; touch {pwned}; "',
    "'; touch {pwned}; '",
    "`touch {pwned}`",
    "$(touch {pwned})",
    "$$(touch {pwned})",
    "$(shell touch {pwned})",
    "in/$sat.tle",
    "a file with spaces 'and' \"quotes\".tle",
    "line one\nline two; touch {pwned}",
    "#not a comment",
]
VARIABLES = {"TLE": "CBERS_SRP_TLE", "SAT": "CBERS_SRP_SAT", "NORAD": "CBERS_SRP_NORAD",
             "FAST": "CBERS_SRP_FAST"}
STAND_IN = """#!/bin/sh
exec "{python}" -c 'import json, os, sys
json.dump({{k: v for k, v in os.environ.items() if k.startswith("CBERS_SRP_")}}
          | {{"argv": sys.argv[1:]}}, open(os.environ["ENV_DUMP"], "w"))' "$@"
"""


@pytest.fixture
def stand_ins(tmp_path):
    """A BIN folder whose ``python`` and ``jupyter`` dump their environment to ENV_DUMP."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for name in ("python", "jupyter"):
        p = bin_dir / name
        p.write_text(STAND_IN.format(python=sys.executable))
        p.chmod(0o755)
    (bin_dir / "stamp").touch()
    return bin_dir


def _make(target, variables, bin_dir, dump, *, dry=False):
    stamp = bin_dir / "stamp"
    argv = [MAKE, "-s", "-o", str(stamp), target, f"BIN={bin_dir}", f"STAMP={stamp}"]
    argv += [f"{k}={v}" for k, v in variables.items()]
    if dry:
        argv.insert(1, "-n")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("CBERS_SRP_", "MAKE"))}
    env["ENV_DUMP"] = str(dump)
    return subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("target", ["book", "pdf", "lab"])
@pytest.mark.parametrize("shape", range(len(HOSTILE)))
def test_the_variables_reach_the_build_verbatim_and_no_shell_runs_them(tmp_path, stand_ins,
                                                                       target, shape):
    pwned = tmp_path / "pwned"
    values = {var: f"{var}: " + HOSTILE[shape].format(pwned=pwned) for var in VARIABLES}
    dump = tmp_path / "env.json"
    proc = _make(target, values, stand_ins, dump)
    assert proc.returncode == 0, proc.stderr
    got = json.loads(dump.read_text())
    assert {var: got[env] for var, env in VARIABLES.items()} == values
    assert got["argv"] == {"book": ["book/build.py"], "pdf": ["book/pdf.py"],
                           "lab": ["lab", "notebooks/"]}[target]
    assert not pwned.exists()


@pytest.mark.parametrize("target", ["book", "pdf", "lab"])
def test_the_recipes_hold_no_variable_a_shell_would_read(tmp_path, stand_ins, target):
    pwned = tmp_path / "pwned"
    hostile = {k: HOSTILE[0].format(pwned=pwned) for k in VARIABLES}
    proc = _make(target, hostile, stand_ins, tmp_path / "env.json", dry=True)
    assert proc.returncode == 0, proc.stderr
    assert "touch" not in proc.stdout and "CBERS_SRP_" not in proc.stdout
    assert not pwned.exists()


def test_the_real_build_refuses_a_missing_tle_in_one_message_naming_it_verbatim(tmp_path):
    """``make book`` with a TLE that does not exist stops before any notebook runs, and says
    which file, as typed; nothing the value holds is run."""
    pwned = tmp_path / "pwned"
    value = str(tmp_path / f'no "such"; touch {pwned}; `touch {pwned}` $(touch {pwned}) $sat.tle')
    venv = Path(sys.executable).parents[1]
    stamp = venv / ".installed-stamp"
    argv = [MAKE, "-s", "-o", str(stamp), "book", f"VENV={venv}", f"TLE={value}"]
    env = {k: v for k, v in os.environ.items() if not k.startswith(("CBERS_SRP_", "MAKE"))}
    env["CBERS_SRP_BOOK_OUT"] = str(tmp_path / "out")
    proc = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert value in proc.stderr + proc.stdout
    assert not pwned.exists()
    assert not (tmp_path / "out" / "_build").exists()


@pytest.mark.parametrize("shape", range(len(HOSTILE)))
def test_python_is_data_too(tmp_path, shape):
    """PYTHON is run by make's own $(shell ...) (to find it, and its version) before any
    recipe: a value that is not a Python is one line, never code."""
    pwned = tmp_path / "pwned"
    value = HOSTILE[shape].format(pwned=pwned)
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    proc = subprocess.run([MAKE, "-s", "venv", f"PYTHON={value}", f"VENV={tmp_path / 'venv'}"],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    if "\n" in value:  # a recipe line would break there: refused before any
        assert "make: PYTHON holds a line break; give the name or the path of a Python" in proc.stderr
    else:
        assert proc.stderr.startswith(f"make: cannot run PYTHON={value} (not on PATH, nor among "
                                      "pyenv's versions)\n")
    assert not pwned.exists() and not (tmp_path / "venv").exists()


@pytest.mark.parametrize("var, words", [("VENV", "make: VENV may hold letters, digits and"),
                                        ("FUZZ_RUNS", "make: FUZZ_RUNS is a number of inputs")])
@pytest.mark.parametrize("shape", range(len(HOSTILE)))
def test_venv_and_fuzz_runs_are_refused_unless_plain(tmp_path, var, words, shape):
    """They name a folder and a count in the recipes and the targets: anything but a plain
    path (a number) is one line, before make reads on."""
    pwned = tmp_path / "pwned"
    value = HOSTILE[shape].format(pwned=pwned)
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    proc = subprocess.run([MAKE, "-n", "fuzz", f"{var}={value}"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0 and words in proc.stderr, proc.stderr
    assert proc.stdout == "" and not pwned.exists()
