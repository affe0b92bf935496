"""Fuzz target for the command line, ``cbers_srp.cli.main``: random argument lists, random
TLE files and random states of the output folder in, an exit status of 0 or 2 out, never a
traceback (issue 14).

Run it for a fixed number of inputs:

    python tests/fuzz_cli.py -runs=20000 -seed=1     # atheris (coverage-guided) if installed
    python tests/fuzz_cli.py --examples 2000         # a seeded pseudo-random run, always there

Each input is a string of bytes that :func:`decode_case` reads as one case, so atheris'
mutations and the seeded generator (:func:`random_case_bytes`) go through the same path:

* the output folder: missing, empty, holding an earlier run's results (with or without
  its manifest), a user's own file, a stale lock of a dead process, a lock held by another
  run, a manifest naming odd files, a path that is a file or lies under one, ``""``;
* ``--tle``: the default, a shipped file, a TLE mutated character by character (the
  seeds of ``tests/fuzz_tle.py``), random bytes, a missing path, a folder; a real set under
  a hostile name (issue 23: markup, ``$`` and mathtext, spreadsheet formula prefixes,
  control characters and ANSI escapes, names shaped like XML, JSON, KVN or CSV), as a TLE
  name line or an OMM's ``OBJECT_NAME``;
* the options, each with values from pools of hostile text (numbers written every way
  Python's ``float`` reads and more, dates outside every range, leap seconds, offsets,
  unicode digits, underscores, huge and tiny values) or random text, and random tokens.

The oracle, :func:`check_case`, runs ``main`` in this process with stdout and stderr
captured and Python's warnings recorded:

* nothing escapes ``main`` (no exception, no ``SystemExit``) and no Python warning is
  issued (it would print two lines of its own on stderr); the status is 0 or 2;
* status 2: stdout is empty, the last line on stderr is the one ``cbers-srp: error: ...``
  line, under 200 characters, after at most a ``cbers-srp: warning:`` line; the folder is
  as it was (the same files with the same bytes; no temporary file, no lock left);
* status 0 of a run: the folder holds the run's files, exactly those its manifest names,
  beside the user's own files (kept, unchanged) and nothing of the earlier run;
* always: no control character but the line feed on stdout or stderr (a name's ESC or CR
  is shown as an escape); every text cell of ``orbit_summary.csv`` that starts with ``=``,
  ``+``, ``-``, ``@``, a tab or a CR is a number or is quoted with ``'``; a run under a
  hostile name that draws its figures draws them all (no mathtext error).

Runs are kept short: ``cli.MAX_STEPS`` is lowered to :data:`FUZZ_MAX_STEPS` while fuzzing (a
longer run is refused with its one line, which is checked too) and figures are drawn only
when the long mode asks (``--figures``).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import hashlib
import io
import json
import os
import pathlib
import random
import re
import shutil
import sys
import tempfile
import warnings

# The TLE seeds; and, as that target does, the path to src/ and atheris if installed.  It
# imports the TLE reader (which it fuzzes itself) before the instrumentation below.
import fuzz_tle  # noqa: E402

atheris = fuzz_tle.atheris


def _wants_atheris(argv) -> bool:
    """Run as a script and not told to use the seeded generator."""
    return not any(a.startswith("--examples") or a in ("random", "--engine=random") for a in argv[1:])


if atheris is not None and __name__ == "__main__" and _wants_atheris(sys.argv):
    # Coverage-guided: the command line's modules instrumented before they are imported.
    with atheris.instrument_imports(include=["cbers_srp"]):
        from cbers_srp import atomic, cli, orbit, shadow, srp, sun, timeutil  # noqa: F401
else:
    from cbers_srp import atomic, cli

from cbers_srp.tle import DATA_DIR  # noqa: E402

FUZZ_MAX_STEPS = 3000
"""``cli.MAX_STEPS`` while fuzzing: every run stays a few tens of milliseconds."""


class FuzzFailure(AssertionError):
    """The command line broke its contract on one input (the message holds the case)."""


# --------------------------------------------------------------------------- decoding


class Reader:
    """Bytes read as choices; past the end every read is 0 (the first choice)."""

    def __init__(self, data: bytes):
        self.data = data
        self.i = 0

    def byte(self) -> int:
        if self.i >= len(self.data):
            return 0
        b = self.data[self.i]
        self.i += 1
        return b

    def below(self, n: int) -> int:
        """An integer in [0, n)."""
        if n <= 256:
            return self.byte() % n
        return (self.byte() << 8 | self.byte()) % n

    def pick(self, seq):
        return seq[self.below(len(seq))]

    def text(self, most: int = 24) -> str:
        n = self.below(most + 1)
        chars = []
        for _ in range(n):
            b = self.byte()
            if b < 160:
                chars.append(chr(32 + b % 95))
            elif b < 200:
                chars.append("0123456789.-+eE_:TZ "[b % 20])
            elif b < 230:
                chars.append(["\u00e9", "\u0661", "\u2003", "\ufeff", "\x00", "\n", "\t",
                              "\udcff", "\u202e", "/"][b % 10])
            else:
                chars.append(chr(0x100 + (b << 4)))
        return "".join(chars)


NUMBERS = ["10", "60", "600", "3600", "1", "0", "-1", "-0", "1e-300", "1e300", "1e6", "1e999",
           "nan", "NaN", "-inf", "inf", "infinity", "1_0", " 5 ", "\u0665", "0x10", "1e3",
           ".5", "5.", "+3", "--1", "", " ", "1" * 30, "9" * 400, "3e-10", "3e-14", "0.001",
           "0.0009", "73049", "73050", "1.5", "2", "0.01", "1e-3", "100", "5000001", "10000000",
           "10000001", "00010", "1,5", "1e", "e3", "٣", "１０"]
DATES = ["2021-01-31", "2021-01-31T06:00:00Z", "2021-01-31 03:00:00-03:00", "3000-01-01",
         "0001-01-01", "2016-12-31T23:59:60Z", "2099-12-31T23:59:00Z", "2099-12-31T23:00:00Z",
         "1900-01-01", "1899-12-31T23:59:59Z", "1900-01-01T00:00:00+01:00", "2021-02-29",
         "2021-01-31T24:00", "2021-01-31T06:00+14:00", "2021-01-31T06:00+25:00", "now", "60",
         "2021", "20210131", "2021-W05-1", "", "2021-01-31T06:00:00.123456789012Z",
         "2021-03-04", "2021-06-21T00:00:00Z", "+2021-01-31", "2021-01-31T06:00:00 Z"]
SATS = ["CBERS 4", "cbers  4", "40336", "44883", "", " ", "99999", "x" * 200, "2014-079A",
        "CBERS 4A (REBUILT FROM REPORT TABLE 6.1)", "1", "\u00e9"]
OPTIONS = [  # (option, pool of values or None for a flag)
    ("--step", NUMBERS), ("--days", NUMBERS), ("--orbits", NUMBERS), ("--chunk-size", NUMBERS),
    ("--start", DATES), ("--sat", SATS), ("--propagator", ["sgp4", "kepler", "numerical", ""]),
    ("--progress", ["on", "off", "auto", "yes"]), ("--no-shadow", None), ("--force", None),
    ("--no-figures", None),
]
TOKENS = ["simulate", "--help", "-h", "--version", "--out", "--tle", "--s", "--st", "-", "--",
          "--bogus", "--step=10", "--days=0.01", "--no-shadow=1", "simulate2", "=", "--force"]


HOSTILE_NAMES = [
    "CBERS 4A<script>alert(document.domain)</script><b onmouseover=alert(2)>X</b>",
    "<img src=x onerror=alert(1)>", "**bold**", "{raw:html}`<i>x</i>`", "SAT $\\frac{1}{$",
    "SAT $\\href{x}{y}$", "$x$ and $$y$$", "a\\$b$", "=HYPERLINK(\"http://x\",\"y\")", "+1+2",
    "-2+3", "@SUM(1)", "\tTAB", "\rCR first", "RED\x1b[31m\x1b[2J", "BELL\x07\x08\x7f\x9b",
    "RLO \u202eEVIL", "[1] SAT", "{SAT}", "<SAT>", "CCSDS_OMM_VERS = 2.0",
    "OBJECT_NAME,NORAD_CAT_ID,MEAN_MOTION", "MEAN_MOTION = 15", "| a | b |", "`code`",
    "[a](javascript:alert(1))", "# heading", "1. listed", "&lt;&amp;", "back\\slash\\",
]
"""Names a user (or an attacker) can give a satellite: each medium's markup (issue 23)."""

_NAMED: dict = {"name": None}  # the hostile name of the current case, for the oracle


def _hostile_name(r: Reader) -> str:
    name = r.pick(HOSTILE_NAMES)
    if r.below(3) == 0:  # with random text around it
        name = r.pick(["", "=", "+", "-", "@", "$", "<", "\x1b"]) + name + r.text(8)
    return name.replace("\n", " ").replace("\x00", "")


def omm_json(name: str, lines) -> str:
    """An OMM (JSON) of the TLE ``lines`` (line 1, line 2) under OBJECT_NAME ``name``."""
    from cbers_srp.tle import load_tle

    t = load_tle("\n".join(["X", *lines]) + "\n")
    return json.dumps([{
        "OBJECT_NAME": name, "OBJECT_ID": "2014-079A", "EPOCH": f"{t.epoch:%Y-%m-%dT%H:%M:%S.%f}",
        "MEAN_MOTION": t.mean_motion_rev_day, "ECCENTRICITY": t.eccentricity,
        "INCLINATION": t.inclination_deg, "RA_OF_ASC_NODE": t.raan_deg,
        "ARG_OF_PERICENTER": t.arg_perigee_deg, "MEAN_ANOMALY": t.mean_anomaly_deg,
        "EPHEMERIS_TYPE": 0, "CLASSIFICATION_TYPE": "U", "NORAD_CAT_ID": t.norad_id,
        "ELEMENT_SET_NO": 999, "REV_AT_EPOCH": 1, "BSTAR": 0.0001,
        "MEAN_MOTION_DOT": 0.0, "MEAN_MOTION_DDOT": 0}])


def _named_set(tmp: pathlib.Path, r: Reader) -> str:
    """A real element set under a hostile name: a TLE's name line or an OMM's OBJECT_NAME."""
    lines = (DATA_DIR / "cbers4_real.tle").read_text().splitlines()[1:3]
    name = _hostile_name(r)
    _NAMED["name"] = name
    if r.below(2):
        f = tmp / "named.tle"
        f.write_text("\n".join([name.strip() or "X", *lines]) + "\n", encoding="utf-8")
    else:
        f = tmp / "named.json"
        f.write_text(omm_json(name, lines), encoding="utf-8")
    return str(f)


def _tle_files(tmp: pathlib.Path, r: Reader) -> str | None:
    """A --tle value, creating the file it names."""
    kind = r.below(11)
    if kind in (9, 10):
        return _named_set(tmp, r)
    if kind == 0:
        return None  # the default TLE
    if kind == 1:
        return str(r.pick(sorted((DATA_DIR).glob("*.tle"))))
    if kind == 2:
        return str(tmp / "missing.tle")
    if kind == 3:
        return str(tmp)  # a folder
    f = tmp / "in.tle"
    if kind in (4, 5, 6):  # a seed mutated character by character
        text = r.pick(fuzz_tle.seeds()).decode("utf-8")
        for _ in range(r.below(4)):
            op, i = r.below(4), r.below(len(text) + 1)
            if op == 0 and text:
                j = min(i, len(text) - 1)
                text = text[:j] + str(r.below(10)) + text[j + 1:]
            elif op == 1:
                text = text[:i] + text[i + 1:]
            elif op == 2:
                text = text[:i] + r.text(3) + text[i:]
            else:
                text = text[:i]
        f.write_bytes(text.encode("utf-8", "surrogatepass"))
    elif kind == 7:
        f.write_bytes(bytes(r.byte() for _ in range(r.below(200))))
    else:
        f.write_text(r.text(300), encoding="utf-8", errors="surrogateescape")
    return str(f)


_TEMPLATE = None  # a folder holding a complete earlier run (made once)


def _template(tmp_root: pathlib.Path) -> pathlib.Path:
    global _TEMPLATE
    if _TEMPLATE is None:
        _TEMPLATE = tmp_root / "template"
        rc = cli.main(["simulate", "--step", "600", "--no-figures", "--out", str(_TEMPLATE)],
                      io.StringIO(), io.StringIO())
        assert rc == 0, "the template run failed"
        for name in cli.FIGURES:  # figures of an earlier run, cheaply
            (_TEMPLATE / name).write_bytes(b"\x89PNG old figure")
        manifest = json.loads((_TEMPLATE / atomic.MANIFEST_NAME).read_text())
        manifest["files"] = list(cli.OUTPUT_FILES)
        (_TEMPLATE / atomic.MANIFEST_NAME).write_text(json.dumps(manifest))
    return _TEMPLATE


def _out_folder(tmp: pathlib.Path, tmp_root: pathlib.Path, r: Reader):
    """An --out value and the folder state it starts in; returns (text, held lock)."""
    out = tmp / "out"
    kind = r.below(12)
    held = None
    if kind == 1:
        out.mkdir()
    elif kind in (2, 3, 4):  # an earlier run; 3: without its manifest; 4: and a user file
        shutil.copytree(_template(tmp_root), out)
        if kind == 3:
            (out / atomic.MANIFEST_NAME).unlink()
        if kind == 4:
            (out / "notes.txt").write_text("mine\n")
    elif kind == 5:
        out.mkdir()
        (out / "notes.txt").write_text("mine\n")
        (out / "torque.csv.bak").write_text("mine too\n")
    elif kind == 6:  # a stale lock (its process is gone) and a stale temporary file
        out.mkdir()
        (out / atomic.LOCK_NAME).write_text("pid 999999999 on host gone, started 2001-01-01T00:00:00Z\n")
        (out / ".torque.csv.cbers-srp-999999999-abc.tmp").write_text("half")
    elif kind == 7:  # another run holds the folder
        out.mkdir()
        held = atomic.FolderLock(out).acquire()
    elif kind == 8:  # a manifest naming files that are not the program's to remove
        out.mkdir()
        (out / "mine.csv").write_text("mine\n")
        (out / atomic.MANIFEST_NAME).write_text(json.dumps(
            {"files": ["../escape.txt", "/etc/hostname", ".hidden", "mine.csv", 7, "a/b"]}
            if r.below(2) else "not json {"))
    elif kind == 9:
        out.write_text("a file\n")
    elif kind == 10:
        (tmp / "f").write_text("a file\n")
        out = tmp / "f" / "sub"
    elif kind == 11:
        return r.pick(["", " ", "\x00", str(out) + "\x00x"]), None
    return str(out), held


def decode_case(data: bytes, tmp: pathlib.Path, tmp_root: pathlib.Path, figures: bool = False):
    """One case from ``data``: ``(argv, out path or None, held lock or None)``; files made in
    ``tmp``."""
    r = Reader(data)
    if r.below(16) == 0:  # raw tokens: the parser itself
        argv = [r.pick(TOKENS) if r.below(2) else r.text(12) for _ in range(r.below(6))]
        return argv, None, None
    argv = ["simulate"]
    _NAMED["name"] = None
    tle = _tle_files(tmp, r)
    if tle is not None:
        argv += ["--tle", tle]
    # A named case runs with no random option half the time: its run should complete.
    for _ in range(r.below(5) if _NAMED["name"] is None or r.below(2) else 0):
        opt, pool = r.pick(OPTIONS)
        if pool is None:
            argv.append(opt)
        else:
            argv += [opt, r.pick(pool) if r.below(4) else r.text(16)]
    # Figures: in the long mode (--figures), and for one named case in 16 (a read past the
    # input's end is 0, so not for those: a run with figures takes a few seconds).
    if not (figures and r.below(64) == 0 or _NAMED["name"] is not None and r.below(16) == 15):
        argv.append("--no-figures")
    out, held = _out_folder(tmp, tmp_root, r)
    if r.below(20) or _NAMED["name"] is not None:
        argv += ["--out", out]
    if r.below(10) == 0 and len(argv) > 2 and _NAMED["name"] is None:  # a token in a random place
        argv.insert(1 + r.below(len(argv) - 1), r.pick(TOKENS) if r.below(2) else r.text(8))
    return argv, (pathlib.Path(out) if out and "\x00" not in out else None), held


# --------------------------------------------------------------------------- the oracle


def _snapshot(folder: pathlib.Path | None) -> dict | None:
    if folder is None or not folder.is_dir():
        return None
    return {p.name: (hashlib.sha1(p.read_bytes()).hexdigest() if p.is_file() else "dir")
            for p in folder.iterdir()}


def check_case(argv, out: pathlib.Path | None, held=None) -> int:
    """Run ``main(argv)`` and check the contract (module docstring); returns the status."""
    before = _snapshot(out)
    before_manifest = set(atomic.read_manifest(out) or []) if before is not None else set()
    stdout, stderr = io.StringIO(), io.StringIO()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            # --help and --version print on sys.stdout (argparse): captured the same way.
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                rc = cli.main(argv, stdout, stderr)
        except BaseException as exc:  # noqa: BLE001 - the point: nothing may escape
            raise FuzzFailure(f"{type(exc).__name__} escaped main: {exc}") from exc
    if caught:
        w = caught[0]
        raise FuzzFailure(f"a Python warning reached stderr: {w.category.__name__}: {w.message}")
    if rc not in (0, 2):
        raise FuzzFailure(f"exit status {rc}")
    for what, text in (("stdout", stdout.getvalue()), ("stderr", stderr.getvalue())):
        bad = _CONTROL.search(text)
        assert bad is None, f"a control character {bad.group(0)!r} on {what}: {text[-300:]!r}"
    err_lines = stderr.getvalue().splitlines()
    if rc == 2:
        assert stdout.getvalue() == "", f"stdout on an error: {stdout.getvalue()!r}"
        assert err_lines, "exit 2 without a line on stderr"
        last = err_lines[-1]
        assert last.startswith("cbers-srp: error: "), f"not an error line: {last!r}"
        assert len(last) < 200, f"{len(last)} characters: {last!r}"
        assert all(x.startswith("cbers-srp: warning: ") for x in err_lines[:-1]), err_lines
        assert len(err_lines) <= 2, err_lines
        after = _snapshot(out)
        if before is not None:
            assert after == before, f"the folder changed on an error: {before} -> {after}"
        else:
            assert not after, f"files left by a failed run: {after}"
        return rc
    assert all(x.startswith("cbers-srp: ") for x in err_lines), err_lines
    if argv[:1] == ["simulate"] and "wrote:" in stdout.getvalue():
        after = _snapshot(out)
        manifest = atomic.read_manifest(out)
        assert manifest, "no manifest after a run"
        hidden = {n for n in after if n.startswith(".")}
        assert hidden == {atomic.MANIFEST_NAME}, f"hidden files left: {hidden}"
        # The user's files: neither the program's names nor named by the earlier manifest.
        mine = {n for n in (before or {}) if not n.startswith(".")
                and n not in cli.OUTPUT_FILES and n not in before_manifest}
        earlier = {n for n in (before or {}) if n in cli.OUTPUT_FILES or n in before_manifest}
        assert set(after) - {atomic.MANIFEST_NAME} == set(manifest) | mine, \
            f"the folder holds {sorted(after)}, the manifest {manifest}, the user's {mine}"
        for n in mine:
            assert after[n] == before[n], f"the user's file {n} changed"
        kept = (earlier - set(manifest)) & set(after)
        assert not kept, f"files of the earlier run kept: {kept}"
        _check_summary_cells(out / "orbit_summary.csv")
        if "--no-figures" not in argv:
            missing = [n for n in cli.FIGURES if not (out / n).read_bytes().startswith(b"\x89PNG")]
            assert not missing, f"figures not drawn: {missing}"
    return rc


_CONTROL = re.compile("[\x00-\x09\x0b-\x1f\x7f-\x9f]")


def _check_summary_cells(path: pathlib.Path) -> None:
    """No text cell of orbit_summary.csv is a spreadsheet formula (OWASP): a cell that
    starts with = + - @ TAB CR is a number, or starts with ' instead."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    for key, value in rows[1:]:
        if value.startswith(("=", "+", "-", "@", "\t", "\r")):
            try:
                float(value)
            except ValueError:
                raise AssertionError(f"orbit_summary.csv: {key} = {value!r} reads as a formula") from None
    if _NAMED["name"] is not None:
        got = dict(rows[1:])["satellite"]
        assert got.lstrip("'") == (_NAMED["name"].strip() or "(no name)") or got.startswith("'"), got


def run_case_bytes(data: bytes, figures: bool = False) -> int:
    root = _root()
    tmp = pathlib.Path(tempfile.mkdtemp(dir=root, prefix="case-"))
    held = None
    old_max, cwd = cli.MAX_STEPS, os.getcwd()
    try:
        cli.MAX_STEPS = FUZZ_MAX_STEPS
        argv, out, held = decode_case(data, tmp, root, figures)
        os.chdir(tmp)  # a relative --out lands here
        try:
            return check_case(argv, out, held)
        except AssertionError as exc:
            raise FuzzFailure(f"{exc}\nargv: {argv!r}\ninput: {data!r}") from None
    finally:
        cli.MAX_STEPS = old_max
        os.chdir(cwd)
        if held is not None:
            held.release()
        shutil.rmtree(tmp, ignore_errors=True)


def _root() -> pathlib.Path:
    """The cases' folder: in the fuzz targets' temporary folder, removed at exit."""
    root = fuzz_tle._tmpdir() / "cli"
    root.mkdir(exist_ok=True)
    return root


# --------------------------------------------------------------------------- engines


def random_case_bytes(rng: random.Random) -> bytes:
    return bytes(rng.getrandbits(8) for _ in range(rng.randrange(4, 64)))


def run_random(n: int, seed: int = 1, figures: bool = False) -> int:
    """``n`` seeded pseudo-random cases through :func:`check_case`; returns ``n``."""
    rng = random.Random(seed)
    for _ in range(n):
        run_case_bytes(random_case_bytes(rng), figures)
    return n


def run_atheris(argv: list[str], figures: bool) -> None:  # pragma: no cover - needs atheris
    corpus = _root() / "corpus"
    corpus.mkdir(exist_ok=True)
    rng = random.Random(1)
    for k in range(64):
        (corpus / f"seed{k:02d}").write_bytes(random_case_bytes(rng))
    fuzz_tle.run_libfuzzer(argv, corpus, 256, lambda data: run_case_bytes(data, figures))


def main(argv=None) -> int:
    argv = list(sys.argv if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    p.add_argument("--examples", type=int, help="seeded pseudo-random: this many cases")
    p.add_argument("--engine", choices=("auto", "atheris", "random"), default="auto")
    p.add_argument("--figures", action="store_true", help="let some cases draw the figures")
    ours, rest = p.parse_known_args(argv[1:])
    runs, seed = fuzz_tle.libfuzzer_flag(rest, "runs"), fuzz_tle.libfuzzer_flag(rest, "seed", 1)
    engine = ours.engine
    if engine == "auto":
        engine = "random" if ours.examples is not None or atheris is None else "atheris"
    if engine == "atheris":
        if atheris is None:
            p.error("atheris is not installed, use --engine random")
        run_atheris([argv[0]] + rest, ours.figures)
        return 0
    n = ours.examples if ours.examples is not None else (runs if runs is not None else 2000)
    run_random(n, seed, ours.figures)
    print(f"fuzz_cli: {n} cases, cbers_srp.cli.main kept its contract")
    return 0


if __name__ == "__main__":
    with contextlib.suppress(KeyboardInterrupt):
        sys.exit(main())
