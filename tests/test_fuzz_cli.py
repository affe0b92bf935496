"""The command line's fuzz target, tests/fuzz_cli.py (issue 14): a short seeded run in
``make test``, a check that its oracle can fail, and that ``make fuzz`` runs it."""

from __future__ import annotations

from pathlib import Path

import pytest

from cbers_srp import cli

import fuzz_cli


def test_fuzz_cli_short():
    """The CLI fuzz target of ``make fuzz`` (tests/fuzz_cli.py), 400 seeded cases: no
    traceback, exit 0 or 2, one line under 200 characters, the folder one run's."""
    assert fuzz_cli.run_random(400, seed=1) == 400


def test_fuzz_cli_oracle_can_fail(monkeypatch):
    """The oracle is not vacuous: a traceback, a long line, a line that is not the error
    line, a file left by a failed run are each caught."""
    # simulate, the default TLE, no option, a new folder, --out given, no token inserted
    good = bytes([1, 0, 0, 0, 1, 1])
    assert fuzz_cli.run_case_bytes(good) == 0

    def raises(args, stdout, stderr):
        raise ZeroDivisionError("a bug")
    for broken, words in [(raises, "ZeroDivisionError escaped main"),
                          (lambda a, o, e: (e.write("cbers-srp: error: " + "x" * 300 + "\n"), 2)[1],
                           "characters"),
                          (lambda a, o, e: (e.write("Traceback (most recent call last):\n"), 2)[1],
                           "not an error line"),
                          (_leaves_a_file, "files left by a failed run")]:
        monkeypatch.setattr(cli, "_simulate", broken)  # build_parser binds it per call
        with pytest.raises(fuzz_cli.FuzzFailure, match=words):
            fuzz_cli.run_case_bytes(good)


def _leaves_a_file(args, stdout, stderr):
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "stray.csv").write_text("x\n")
    stderr.write("cbers-srp: error: something\n")
    return 2


def test_make_fuzz_runs_both_targets():
    text = (Path(__file__).resolve().parents[1] / "Makefile").read_text()
    rule = text[text.index("\nfuzz:"):].split("\n\n")[0]
    assert "tests/fuzz_tle.py -runs=$(FUZZ_RUNS)" in rule
    assert "tests/fuzz_cli.py -runs=$(FUZZ_RUNS)" in rule


def _named_case(name: str, tle: bool) -> bytes:
    """The bytes of a case: simulate, a set under HOSTILE_NAMES' ``name`` (a TLE, else an OMM
    JSON), no option, no figure, a new folder (see fuzz_cli.decode_case)."""
    return bytes([1, 9, fuzz_cli.HOSTILE_NAMES.index(name), 1, int(tle), 0, 0, 0, 1])


def test_fuzz_cli_hostile_names_pass_and_the_oracle_sees_a_formula_or_a_control(monkeypatch,
                                                                              tmp_path):
    """Issue 23: a hostile name's run passes the oracle; the same run with the CSV cell or the
    terminal text left raw is caught.  (The TLE and OMM readers refuse a name with a control
    character; a path holds one, and the messages name paths.)"""
    formula = "=HYPERLINK(\"http://x\",\"y\")"
    for tle in (True, False):
        assert fuzz_cli.run_case_bytes(_named_case(formula, tle)) == 0
    escape = ["simulate", "--tle", str(tmp_path / "in\x1b[2J\r.tle"), "--out", str(tmp_path / "o")]
    assert fuzz_cli.check_case(escape, tmp_path / "o") == 2
    monkeypatch.setattr(cli, "csv_cell", lambda v: v)
    with pytest.raises(fuzz_cli.FuzzFailure, match="reads as a formula"):
        fuzz_cli.run_case_bytes(_named_case(formula, True))
    monkeypatch.setattr(cli, "terminal_text", str)
    with pytest.raises(AssertionError, match="control character"):
        fuzz_cli.check_case(escape, tmp_path / "o")
