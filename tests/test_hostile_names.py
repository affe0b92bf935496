"""Issue 23, the third round of hostile input: names are data, the folder lock follows no
link, sizes are checked before anything is allocated, and a name line is a name.

The command line's cases run the installed ``cbers-srp`` (the environment's console script),
as a user does; the library's cases call the entry points.
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cbers_srp import budget, facts, seasons, srp
from cbers_srp._validate import MAX_EPOCHS
from cbers_srp.atomic import LOCK_NAME
from cbers_srp.omm import detect_format
from cbers_srp.tle import DATA_DIR, load_tle, read_tles

from fuzz_cli import omm_json

CBERS_SRP = Path(sys.executable).with_name("cbers-srp")
LINES = (DATA_DIR / "cbers4_real.tle").read_text().splitlines()[1:3]
FAST = ["--step", "600"]


def cbers_srp(*argv, timeout=300):
    return subprocess.run([str(CBERS_SRP), *map(str, argv)], capture_output=True, text=True,
                          timeout=timeout, env=dict(os.environ, MPLBACKEND="Agg"))


def one_error_line(proc) -> str:
    lines = proc.stderr.splitlines()
    assert proc.returncode == 2 and proc.stdout == "", (proc.returncode, proc.stdout, proc.stderr)
    assert len(lines) == 1 and lines[0].startswith("cbers-srp: error: "), proc.stderr
    assert len(lines[0]) < 200 and "Traceback" not in proc.stderr
    return lines[0]


def named_tle(folder: Path, name: str) -> Path:
    f = folder / "named.tle"
    f.write_text("\n".join([name, *LINES]) + "\n", encoding="utf-8")
    return f


def named_omm(folder: Path, name: str) -> Path:
    f = folder / "named.json"
    f.write_text(omm_json(name, LINES), encoding="utf-8")
    return f


def summary(folder: Path) -> dict:
    with open(folder / "orbit_summary.csv", newline="", encoding="utf-8") as f:
        return dict(list(csv.reader(f))[1:])


# ----------------------------------------------------------------------- names in figures and CSV


@pytest.mark.parametrize("name", ["SAT $\\frac{1}{$", "SAT $\\href{x}{y}$", "PRICE $5 and $6"])
def test_a_name_with_dollars_draws_every_figure_and_keeps_its_dollars(tmp_path, name):
    """Was: a mathtext traceback from simulate; other $ names changed in every title."""
    out = tmp_path / "o"
    proc = cbers_srp("simulate", "--tle", named_tle(tmp_path, name), *FAST, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""                       # no warning either
    pngs = sorted(out.glob("*.png"))
    assert len(pngs) == 7 and all(p.read_bytes()[:4] == b"\x89PNG" for p in pngs)
    assert summary(out)["satellite"] == name
    assert f"simulate: {name} (NORAD" in proc.stdout


@pytest.mark.parametrize("name, cell", [
    ('=HYPERLINK("http://x","y")', '\'=HYPERLINK("http://x","y")'), ("+1+2", "'+1+2"),
    ("-2+3", "'-2+3"), ("@SUM(1)", "'@SUM(1)"), ("CBERS 4", "CBERS 4"),
])
@pytest.mark.parametrize("fmt", ["tle", "omm"])
def test_a_name_is_never_a_spreadsheet_formula(tmp_path, name, cell, fmt):
    """Was: =HYPERLINK(...) as the first character of its cell in orbit_summary.csv."""
    src = (named_tle if fmt == "tle" else named_omm)(tmp_path, name)
    out = tmp_path / "o"
    proc = cbers_srp("simulate", "--tle", src, *FAST, "--no-figures", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert summary(out)["satellite"] == cell


def test_a_tab_or_cr_first_in_an_omm_name_is_refused_or_quoted(tmp_path):
    for name in ("\tTAB", "\rCR"):
        out = tmp_path / f"o{ord(name[0])}"
        proc = cbers_srp("simulate", "--tle", named_omm(tmp_path, name), *FAST, "--no-figures",
                         "--out", out)
        if proc.returncode == 0:
            assert summary(out)["satellite"][:1] in ("'", name.strip()[:1])
        else:
            assert "\x1b" not in one_error_line(proc) and "\r" not in proc.stderr


@pytest.mark.parametrize("name", [
    "CBERS 4A<script>alert(document.domain)</script><b onmouseover=alert(2)>X</b>",
    "**bold** {raw:html}`<i>x</i>` [a](javascript:x) <img src=x onerror=alert(1)>",
])
def test_a_markup_name_is_printed_and_written_as_it_is(tmp_path, name):
    out = tmp_path / "o"
    proc = cbers_srp("simulate", "--tle", named_omm(tmp_path, name), *FAST, "--no-figures",
                     "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert summary(out)["satellite"] == name and f"simulate: {name} (NORAD" in proc.stdout


def test_controls_in_a_message_are_shown_as_escapes(tmp_path):
    """A path (or a value) with ESC, CR or a bidirectional override reaches the terminal
    escaped, in one line."""
    bad = tmp_path / "in\x1b[2J\r\u202e.tle"
    line = one_error_line(cbers_srp("simulate", "--tle", bad, "--out", tmp_path / "o"))
    assert "\\x1b[2J" in line and "\\x0d" in line and "\\u202e" in line
    assert not any(c in line for c in "\x1b\r\u202e")


# ----------------------------------------------------------------------- name lines are names


@pytest.mark.parametrize("name", [
    "<b>SAT</b>", "<?xml version='1.0'?>", "[1] SAT", "{SAT}", "CCSDS_OMM_VERS = 2.0",
    "MEAN_MOTION = 15", "OBJECT_NAME,NORAD_CAT_ID,MEAN_MOTION,EPOCH", "  [indented",
])
def test_a_tle_name_line_is_a_name_whatever_it_holds(tmp_path, name):
    """Was: '[1] SAT' gave "not valid JSON"; '<', '{', KVN- and CSV-shaped names likewise."""
    text = "\n".join([name, *LINES]) + "\n"
    assert detect_format(text) == "TLE"
    (t,) = read_tles(text)
    assert t.name == name.strip() and t.norad_id == 40336
    out = tmp_path / "o"
    proc = cbers_srp("simulate", "--tle", named_tle(tmp_path, name), *FAST, "--no-figures",
                     "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert summary(out)["elements_format"] == "TLE"


def test_real_omm_files_are_still_told_apart():
    omm = Path(__file__).parent / "data" / "omm"
    for suffix, fmt in (("json", "OMM JSON"), ("csv", "OMM CSV"), ("xml", "OMM XML"),
                        ("kvn", "OMM KVN")):
        assert detect_format((omm / f"cbers4a.{suffix}").read_text()) == fmt


# ----------------------------------------------------------------------- the folder lock


def test_a_lock_file_that_is_a_symlink_is_refused_and_its_target_untouched(tmp_path):
    """Was: the run overwrote the link's target with its pid line, then removed the link."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    out = tmp_path / "o"
    out.mkdir()
    (out / LOCK_NAME).symlink_to(victim)
    line = one_error_line(cbers_srp("simulate", *FAST, "--no-figures", "--out", out))
    assert "symbolic link" in line and LOCK_NAME in line
    assert victim.read_text() == "precious\n"
    assert (out / LOCK_NAME).is_symlink() and os.readlink(out / LOCK_NAME) == str(victim)
    assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]


def test_a_dangling_symlink_or_a_hard_link_as_lock_is_refused(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / LOCK_NAME).symlink_to(tmp_path / "nothing-here")
    assert "symbolic link" in one_error_line(cbers_srp("simulate", *FAST, "--no-figures",
                                                       "--out", out))
    assert not (tmp_path / "nothing-here").exists()
    (out / LOCK_NAME).unlink()
    mine = tmp_path / "mine.txt"
    mine.write_text("mine\n")
    os.link(mine, out / LOCK_NAME)
    assert "hard link" in one_error_line(cbers_srp("simulate", *FAST, "--no-figures",
                                                   "--out", out))
    assert mine.read_text() == "mine\n"


def test_a_stale_regular_lock_file_is_still_taken_over(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / LOCK_NAME).write_text("pid 999999999 on host gone, started 2001-01-01T00:00:00Z\n")
    proc = cbers_srp("simulate", *FAST, "--no-figures", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert not (out / LOCK_NAME).exists()


# ----------------------------------------------------------------------- sizes before allocating


TLE = load_tle(None)


@pytest.mark.parametrize("kwargs, words", [
    ({"days": 365, "step_s": 0.01}, "days = 365 at step_s = 0.01 s: 3,153,600,001 epochs"),
    ({"days": 1e9}, "days = 1e+09 at step_s = 60 s"),
    ({"step_s": "60"}, "step_s: expected a number, got a string"),
    ({"days": None}, "days: expected a number, got None"),
    ({"step_s": True}, "step_s: expected a number, got a boolean"),
    ({"days": float("nan")}, "days: expected a finite number"),
    ({"step_s": -1.0}, "step_s: expected a positive number"),
    ({"days": 0.01}, "days: 0.01 days is shorter than one orbit"),
    ({"days": 0.1}, "days: 0.1 days from this start hold no complete orbit"),
])
def test_year_history_refuses_before_allocating_naming_the_argument(kwargs, words):
    """Was: MemoryError, numpy's TypeError, or "history" named for a short span.  The
    3.2e9-epoch request would need 1.2 TB: refused at once (a MemoryError otherwise)."""
    with pytest.raises(ValueError) as err:
        seasons.year_history(TLE, **kwargs)
    assert str(err.value).startswith(words), str(err.value)
    if "epochs" in words:
        assert f"{MAX_EPOCHS:,}" in str(err.value)


def test_torque_history_refuses_too_many_epochs_before_allocating():
    """Was: OSError (Cannot allocate memory) from the worker module for 5e7 epochs.  The
    time axis is a range (no array is made for it) and the refusal comes before the table."""
    with pytest.raises(ValueError, match=r"^t: 50,000,000 epochs .* more than the 10,000,000"):
        srp.torque_history(TLE, range(50_000_000))
    assert len(srp.torque_history(TLE, np.arange(3) * 60.0)) == 3  # a small run still runs


def test_every_torque_run_refuses_too_many_epochs_before_its_table():
    """torque_table.run_torques, under torque_history, the seasons, the facts and the
    environment's tables: the same limit, named the same way."""
    from cbers_srp.torque_table import run_torques

    with pytest.raises(ValueError, match=r"^t: 10,000,001 epochs"):
        run_torques(TLE, range(MAX_EPOCHS + 1))


@pytest.mark.parametrize("call, words", [
    (lambda: facts.propagation_limit(TLE, 1e9), "days = 1e+09 at step_s = 600 s"),
    (lambda: facts.propagation_limit(TLE, 30.0, step_s="600"), "step_s: expected a number"),
    (lambda: facts.first_eclipse(TLE, 1e7), "days = 1e+07 at step_s = 60 s"),
    (lambda: facts.first_eclipse(TLE, None), "days: expected a number, got None"),
    (lambda: budget.sampled_orbits(TLE, 1e9), "days = 1e+09 at every_s = 86400 s"),
])
def test_the_facts_and_the_budget_refuse_a_span_too_large_before_allocating(call, words):
    """Spans given in days (the chapters' search windows, the budget's sampled orbits): a
    span of 1e9 days was a MemoryError from numpy's arange; refused at the edge instead."""
    with pytest.raises(ValueError) as err:
        call()
    assert str(err.value).startswith(words), str(err.value)
