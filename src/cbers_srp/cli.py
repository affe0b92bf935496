"""The command line: ``cbers-srp simulate`` runs the simulation chapter for one TLE.

``cbers-srp simulate --tle FILE --out DIR`` (also ``python -m cbers_srp simulate ...``)
propagates the orbit, computes :func:`cbers_srp.srp.torque_history` over the span, finds the
eclipses, and writes into ``DIR``:

``torque.csv``
    ``time_utc`` (ISO 8601 UTC, ``Z`` suffix; milliseconds, or finer when a step needs it)
    then exactly the columns of :data:`cbers_srp.srp.TORQUE_HISTORY_COLUMNS`; one row per
    time step, ``floor(span / step) + 1`` rows, the first at ``--start``.  Numbers are
    written with Python's ``repr`` (shortest text that reads back to the same float64).
``orbit_summary.csv``
    ``key,value`` rows: the satellite, its TLE, the run's settings, the orbit's constants
    (:meth:`cbers_srp.orbit.KeplerOrbit.summary`, the report's Table 6.2) and the run's
    statistics.
``momentum.csv``
    ``time_utc``, then :func:`cbers_srp.momentum.momentum_table` of the facet torque (no
    prefix) and Fuming-Kuga's (``fk_``): ``t_s``, the inertial angular impulse from the first
    step ``Hx_Nms, Hy_Nms, Hz_Nms, H_norm_Nms`` and the reaction wheels' momentum in body axes
    ``hw_x_Nms, hw_y_Nms, hw_z_Nms, hw_norm_Nms`` (wheels empty at the first step; sign
    ``h = +A H``, ``dh/dt = N - omega x h``; issue 13's ``-N`` form differs in sign only).
    ``orbit_summary.csv`` adds the per-orbit secular build-up (:data:`cbers_srp.budget.SUMMARY_KEYS`).
``eclipses.csv``
    :func:`cbers_srp.shadow.eclipse_intervals` with the positions (crossings refined to
    better than 0.1 s), conical shadow; times ISO 8601 UTC, an empty field for an entry or
    exit outside the span.  The geometry of the orbit: written with ``--no-shadow`` too.
seven PNG figures (:data:`FIGURES`)
    drawn by :mod:`cbers_srp.plotting` with matplotlib's Agg backend, from at most
    :data:`MAX_PLOT_POINTS` evenly spaced time steps.

One run owns ``DIR`` (issue 14, the module ``atomic``): it holds a lock on it for its whole
life (a second run on it is refused at once, naming the first); files are staged
(:class:`cbers_srp.atomic.Staging`), each written under a temporary name in ``DIR``; then,
in this order, every file is flushed to disk, the summary is written to stdout and flushed,
and only then are all files renamed to their final names in one journalled commit that no
signal can split.  With ``--force`` the commit also removes the earlier run's files that
this run does not write (those named by its manifest, ``.cbers-srp-manifest.json``, and the
program's own file names), and nothing else.  So an interrupted or failed run leaves no
file under a final name, and a folder never holds the files of two runs.

Errors of the user's input or of the environment (a missing or bad TLE file, an unknown
satellite, a bad number or date, an output folder that cannot be written, already holds
results or is in use, a full disk, stdout that cannot be written) end the run with exit
status 2 and one line on stderr, under 200 characters, starting ``cbers-srp: error:``.  Any
other exception is a bug and keeps its traceback (``tests/fuzz_cli.py`` looks for them).
Ctrl-C (SIGINT), SIGTERM or SIGHUP: the temporary files are removed, one line on stderr,
exit status 130, 143 or 129.

Progress: on stderr, per slice of the time axis and per output stage, when stderr is a
terminal (one line rewritten in place) or when the run has at least
:data:`LONG_RUN_STEPS` time steps (one line per 10 %); otherwise, and always with
``--progress off``, nothing but the warnings and errors is written to stderr, so that a
short run's output is deterministic.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import datetime as _dt
import errno
import io
import math
import os
import pathlib
import signal
import sys
import textwrap
import warnings

import numpy as np

from . import __version__
from ._validate import decimal_text, whole_text
from .atomic import (FolderBusyError, FolderLock, Staging, UnsafeLockError, read_manifest,
                     recover, remove_stale_temporaries, replace_file)
from .orbit import MAX_SPAN_DAYS, PropagationError, PropagationRangeWarning, utc_of_seconds
from .textsafe import csv_cell, terminal_text
from .tle import DEFAULT_TLE_PATH, TleError

__all__ = ["main", "build_parser", "CliError", "OUTPUT_FILES", "FIGURES"]

PROG = "cbers-srp"

FIGURES = {
    "torque_components_time.png": "Nx, Ny, Nz against time (report Figs 6.6-6.8)",
    "torque_components_true_anomaly.png": "Nx, Ny, Nz against true anomaly (Figs 6.11-6.13)",
    "torque_norm.png": "|N| against time (Fig. 6.10)",
    "shadow_torque.png": "Earth's shadow and the facet torque's |N|",
    "ground_track.png": "ground track (Figs 6.2, 6.4, 6.5)",
    "orbit_3d.png": "the orbit in TEME (Figs 6.1, 6.3)",
    "wheel_momentum.png": "the reaction wheels' momentum, body axes (not in the report)",
}
"""The figures ``simulate`` writes, by file name."""

DATA_FILES = ("torque.csv", "momentum.csv", "orbit_summary.csv", "eclipses.csv")
OUTPUT_FILES = DATA_FILES + tuple(FIGURES)
"""Every file ``simulate`` writes; any of them already in ``--out`` needs ``--force``."""

MAX_STEPS = 5_000_000
"""Most time steps per run (the history takes 152 bytes per step in memory, the body frames
72 and the momentum table 136; the CSVs ~330 and ~350)."""

LONG_RUN_STEPS = 200_000
"""From this many time steps a run takes more than a few seconds: progress is shown."""

MAX_PLOT_POINTS = 20_000
"""Most time steps drawn per figure (evenly spaced); the CSV keeps every step."""

MIN_STEP_S = 1e-3
"""Shortest --step, s.  The time axis is float64 seconds from the TLE epoch; over the dates
the program supports (1900-2100, up to 143 years from a TLE epoch of 1957-2056) those are
spaced up to 9.5e-7 s apart, so a step must be far larger to make an even grid: 1 ms is
1000 times that (a 3e-10 s step gave repeated times, and a 1e-300 s step a step count of
300 digits)."""

MAX_DAYS = 73_049
"""Longest --days: 1900-01-01 to 2100-01-01, the dates the program supports."""

MAX_ORBITS = 10_000_000
"""Most --orbits: more than any orbit fits in 1900-2100 (1.3 million of the shortest, 80 min)."""

_CSV_ROWS_PER_WRITE = 50_000
_SUN_FROM = np.datetime64("1900-01-01", "ns")  # cbers_srp.sun's checked span
_SUN_TO = np.datetime64("2100-01-01", "ns")


class CliError(Exception):
    """A mistake in the user's input: the message is one line saying what to fix."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own: usage + message over two lines, exit 2
        # The pointer to --help where the line has room (a message stays under 200 chars).
        more = f" (see '{self.prog} --help')" if len(message) <= 120 else ""
        raise CliError(f"{message}{more}")

    def _print_message(self, message, file=None):
        # argparse's own drops a failed write silently (--help > /dev/full: exit 0, no text).
        if not message:
            return
        file = file or sys.stderr
        try:
            file.write(message)
            file.flush()
        except (AttributeError, OSError, ValueError) as exc:
            _silence(file)
            why = getattr(exc, "strerror", None) or "it is closed"
            raise CliError(f"cannot write to stdout ({why})") from None


# --------------------------------------------------------------------------- argument types


def _arg(text: str, most: int = 40) -> str:
    """An argument as the messages show it: quoted, at most ``most`` characters."""
    return repr(_printable(text) if len(text) <= most else _printable(text[:most - 3]) + "...")


def _hint(text: str) -> str:
    return "; write numbers without '_'" if "_" in text else ""


def _number(text: str, what: str) -> float:
    # A number on the command line is ASCII decimal, as a user types it (_validate).
    if text.strip().lstrip("+-").lower() in ("nan", "inf", "infinity"):
        raise argparse.ArgumentTypeError(f"expected a finite number ({what}), got {_arg(text)}")
    try:
        x = decimal_text(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {_arg(text)}{_hint(text)}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number ({what}), got {_arg(text)}")
    return x


def _positive_seconds(text: str) -> float:
    x = _number(text, "a number of seconds > 0")
    if x <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0 seconds, got {_arg(text)}")
    if x < MIN_STEP_S:
        raise argparse.ArgumentTypeError(
            f"must be at least {MIN_STEP_S:g} s (finer steps are uneven in float64 seconds "
            f"over 1900-2100), got {_arg(text)}")
    return x


def _positive_days(text: str) -> float:
    x = _number(text, "a number of days > 0")
    if x <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0 days, got {_arg(text)}")
    if x > MAX_DAYS:
        raise argparse.ArgumentTypeError(
            f"must be at most {MAX_DAYS:,} days (1900-2100, the dates this program "
            f"supports), got {_arg(text)}")
    return x


def _whole(text: str, top: int, why: str) -> int:
    try:
        n = whole_text(text, top)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a whole number >= 1, got {_arg(text)}{_hint(text)}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {_arg(text)}")
    if n > top:
        raise argparse.ArgumentTypeError(f"must be at most {top:,} ({why}), got {_arg(text)}")
    return n


def _orbit_count(text: str) -> int:
    return _whole(text, MAX_ORBITS, "more orbits than fit in 1900-2100")


def _chunk_size(text: str) -> int:
    return _whole(text, MAX_STEPS, "the most time steps of a run")


def _utc_time(text: str) -> np.datetime64:
    from .timeutil import parse_iso_utc

    try:
        clean, offset_min = parse_iso_utc(text, "--start")
    except ValueError as exc:
        if "leap second" in str(exc):
            raise argparse.ArgumentTypeError(
                f"{_arg(text)} is a leap second, which numpy's UTC time scale cannot hold; "
                "give :59.999 or the next minute's :00") from None
        raise argparse.ArgumentTypeError(
            f"cannot read {_arg(text)} as a UTC date and time; expected ISO 8601, "
            f"e.g. 2021-01-31 or 2021-01-31T06:30:00Z") from None
    # The year first: numpy would wrap a date outside datetime64[ns] (3000 -> 1830).
    if not 1900 <= int(clean[:clean.index("-", 1)]) <= 2100:
        raise argparse.ArgumentTypeError(_outside_dates(text))
    try:
        t = np.datetime64(clean, "ns") + np.timedelta64(-offset_min, "m")
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"cannot read {_arg(text)} as a UTC date and time; expected ISO 8601, "
            f"e.g. 2021-01-31 or 2021-01-31T06:30:00Z") from None
    if not _SUN_FROM <= t < _SUN_TO:
        raise argparse.ArgumentTypeError(_outside_dates(text))
    return t


def _outside_dates(text: str) -> str:
    return (f"{_arg(text)} is outside 1900-2100, the dates this program supports (its Sun "
            "position model's span)")


def _out_dir(text: str) -> pathlib.Path:
    # pathlib reads '' as '.', which would write into the current folder unasked.
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path; give a folder, e.g. --out results/")
    if "\0" in text:
        raise argparse.ArgumentTypeError("a path cannot hold a NUL character")
    return pathlib.Path(text)


def _printable(text: str) -> str:
    """``text`` with the bytes of a non-UTF-8 file name (decoded by Python as surrogates)
    as \\xNN escapes: a UTF-8 stream refuses to write surrogates."""
    try:
        raw = text.encode("utf-8", "surrogateescape")
    except UnicodeEncodeError:
        raw = text.encode("utf-8", "backslashreplace")
    return raw.decode("utf-8", "backslashreplace")


def _display(path, most: int = 60) -> str:
    """A path for a message: printable (:func:`_printable`), at most ``most`` characters
    (the end kept), so that a message stays one line under 200 characters."""
    text = _printable(os.fsdecode(path) if isinstance(path, (str, bytes, os.PathLike))
                      else str(path))
    text = terminal_text(text)
    return text if len(text) <= most else "..." + text[3 - most:]


# --------------------------------------------------------------------------- the parser


def build_parser() -> argparse.ArgumentParser:
    """The ``cbers-srp`` argument parser (its ``--help`` texts are the user's manual)."""
    parser = _Parser(
        prog=PROG,
        description="The solar-radiation-pressure torque on CBERS-4A from a TLE: the "
                    "simulation of the report's chapter 6 on the command line.",
        epilog=f"Run '{PROG} simulate --help' for the options of a simulation. Exit status: "
               "0 done, 2 bad input (one line on stderr says what to fix), 130/143/129 "
               "interrupted (SIGINT/SIGTERM/SIGHUP).")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True,
                                parser_class=_Parser)
    sim = sub.add_parser(
        "simulate", help="propagate a TLE, compute the SRP torque, write CSV files and figures",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=textwrap.fill(
            "Propagate a TLE over a span of time, compute the solar-radiation-pressure "
            "torque on the satellite (the CBERS-4A facet model with its sun-tracking "
            "array, and the Fuming-Kuga model of the report, Eq. 5.12-5.14), find the "
            "eclipses, and write the results into --out.", 79),
        epilog=(
            "files written into DIR:\n"
            "  torque.csv          time_utc (ISO 8601 UTC) then the torque_history columns:\n"
            "                      t_s [s since the TLE epoch], angles [deg], shadow [fraction\n"
            "                      of the Sun seen, 0-1], forces [N], torques [N m], body axes\n"
            "  orbit_summary.csv   key,value: satellite, TLE, settings, orbit constants [km,\n"
            "                      km/s, s] (report Table 6.2), run statistics, the secular\n"
            "                      build-up per orbit [N m s] and the wheels it fills (assumed)\n"
            "  momentum.csv        time_utc, t_s, then for the facet model and Fuming-Kuga (fk_):\n"
            "                      the inertial angular impulse Hx/Hy/Hz/H_norm [N m s] and the\n"
            "                      wheels' momentum in body axes hw_x/hw_y/hw_z/hw_norm [N m s]\n"
            "  eclipses.csv        eclipse entries/exits [ISO 8601 UTC], durations [s]\n"
            + "".join(f"  {k:<34} {v}\n" for k, v in FIGURES.items()) +
            "\nThe span is --days days when given, else --orbits orbital periods (86400 s / the\n"
            "TLE's mean motion in rev/day); it has floor(span / step) + 1 time steps, the first\n"
            "at --start. Existing results in DIR are kept unless --force, which replaces the\n"
            "earlier run as a whole (its other files go; yours stay). Files appear only when\n"
            "all are complete: an interrupted run leaves none half-written. One run at a time\n"
            "per DIR. Dates: 1900-2100.\n"
            "\nThe Fuming-Kuga model and the CBERS-4A facet model hold only for CBERS-4A\n"
            "(NORAD 44883); for another satellite they are computed all the same, with a note.\n"
            "\nexample:\n"
            f"  {PROG} simulate --orbits 2 --step 5 --out results/\n"
            f"  {PROG} simulate --tle active.tle --sat 'CBERS 4' --days 1 --out cbers4/"))
    _add_simulate_arguments(sim)
    sim.set_defaults(func=_simulate)
    _add_fetch_command(sub)
    _add_screen_command(sub)
    return parser


def _add_simulate_arguments(sim) -> None:
    """The options of ``simulate`` (their ``--help`` texts are the user's manual)."""
    _add_element_options(sim)
    sim.add_argument(
        "--orbits", metavar="N", type=_orbit_count, default=1,
        help="span as a whole number of orbital periods (default 1); ignored when --days "
             "is given")
    sim.add_argument(
        "--days", metavar="D", type=_positive_days, default=None,
        help=f"span in days of 86400 s (a decimal number > 0, at most {MAX_DAYS:,}); overrides "
             "--orbits. Beyond "
             f"{MAX_SPAN_DAYS:g} days from the TLE epoch a warning is printed (one TLE says "
             "little about the orbit that far) and the run goes on")
    sim.add_argument(
        "--step", metavar="SECONDS", type=_positive_seconds, default=10.0,
        help=f"time step in seconds, at least {MIN_STEP_S:g} (default 10). At most "
             f"{MAX_STEPS:,} steps per run")
    sim.add_argument(
        "--start", metavar="UTC", type=_utc_time, default=None,
        help="start time, ISO 8601, UTC unless it carries an offset (e.g. 2021-01-31T06:00:00Z "
             "or 2021-01-31), in 1900-2100. Default: the TLE epoch")
    sim.add_argument(
        "--propagator", choices=("sgp4", "kepler"), default="sgp4",
        help="sgp4 (default; SGP4 with WGS72, TEME) or kepler (the report's two-body orbit "
             "with the TLE's elements held fixed)")
    sim.add_argument(
        "--no-shadow", action="store_true",
        help="ignore Earth's shadow in the torque (the Sun always seen, as the report did). "
             "eclipses.csv still lists the conical shadow's eclipses")
    sim.add_argument(
        "--chunk-size", metavar="N", type=_chunk_size, default=None,
        help="time steps per vectorised block of the torque computation (default "
             "cbers_srp.srp.DEFAULT_CHUNK_SIZE = 16384); bounds the working memory, does not "
             "change the numbers")
    sim.add_argument(
        "--no-figures", action="store_true",
        help="write the three CSV files only, no PNG figures (faster)")
    sim.add_argument(
        "--progress", choices=("auto", "on", "off"), default="auto",
        help="progress on stderr: auto (default) shows it when stderr is a terminal or the "
             f"run has at least {LONG_RUN_STEPS:,} time steps; on; off")
    sim.add_argument(
        "--force", action="store_true",
        help="replace the results of an earlier run in DIR as a whole: its files that this run "
             "does not write are removed at the end (without --force such a DIR is refused); "
             "other files in DIR are never touched")
    sim.add_argument(
        "--out", metavar="DIR", type=_out_dir, required=True,
        help="output folder (created if missing, parents included)")


# --------------------------------------------------------------------------- progress


_ACTIVE = None  # the run's _Progress, so that an error line starts on a line of its own


def _end_progress_line(stderr) -> None:
    global _ACTIVE
    if _ACTIVE is not None and _ACTIVE.dangling and _ACTIVE.stream is stderr:
        stderr.write("\n")
    _ACTIVE = None


class _Progress:
    """Percentages on stderr: rewritten in place on a terminal, else one line per 10 %."""

    def __init__(self, stream, mode: str, n_steps: int):
        try:
            self.tty = bool(stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self.stream = stream
        self.enabled = mode == "on" or (mode == "auto" and (self.tty or n_steps >= LONG_RUN_STEPS))
        self.label = ""
        self._last = -1
        self.dangling = False  # a terminal line without its newline yet
        global _ACTIVE
        _ACTIVE = self

    def start(self, label: str) -> None:
        self.label, self._last = label, -1
        self.update(0.0)

    def update(self, fraction: float) -> None:
        if not self.enabled:
            return
        pct = int(math.floor(100.0 * min(max(fraction, 0.0), 1.0) + 1e-9))
        if self.tty:
            if pct != self._last:
                end = "\n" if pct == 100 else ""
                self.stream.write(f"\r{PROG}: {self.label}: {pct:3d} %{end}")
                self.stream.flush()
                self.dangling = pct != 100
        else:
            tenth = pct // 10
            if tenth != self._last:
                self.stream.write(f"{PROG}: {self.label}: {10 * tenth} %\n")
                self.stream.flush()
            self._last = tenth
            return
        self._last = pct


# --------------------------------------------------------------------------- helpers


def _iso(t64: np.ndarray, unit: str) -> np.ndarray:
    return np.char.add(np.datetime_as_string(t64, unit=unit), "Z")  # type: ignore[call-overload]


def _time_unit(t64: np.ndarray) -> str:
    """The coarsest of ms, us, ns that writes every time exactly."""
    ns = t64.view(np.int64)
    if not (ns % 1_000_000).any():
        return "ms"
    if not (ns % 1_000).any():
        return "us"
    return "ns"


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _fmt_span(seconds: float) -> str:
    if seconds >= 2 * 86400:
        return f"{seconds / 86400:.4g} days"
    if seconds >= 2 * 3600:
        return f"{seconds / 3600:.4g} h"
    return f"{seconds / 60:.4g} min"


# --------------------------------------------------------------------------- elements in


def _norad_number(text: str) -> int:
    from .celestrak import parse_norad

    try:
        return parse_norad(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a NORAD catalogue number (1-999999999), got {_arg(text)}{_hint(text)}") from None


def _add_element_options(sim) -> None:
    """--tle / --norad (one or the other) and --sat."""
    src = sim.add_mutually_exclusive_group()
    src.add_argument(
        "--tle", metavar="FILE", default=None,
        help="orbital elements: a TLE file (two- or three-line sets) or a CCSDS OMM in JSON, "
             "CSV, XML or KVN (as CelesTrak serves them), told apart by content; gzip is "
             "unpacked, '-' reads standard input. Default: the CBERS-4A TLE rebuilt from the "
             "report's Table 6.1 (not a real TLE; the report's own is lost), "
             f"{DEFAULT_TLE_PATH.name}")
    src.add_argument(
        "--norad", metavar="N", type=_norad_number, default=None,
        help="today's elements of NORAD catalogue number N from CelesTrak's GP query "
             "(needs the network; answers are cached for 2 hours under $XDG_CACHE_HOME/"
             "cbers-srp, as CelesTrak asks; see 'cbers-srp fetch')")
    sim.add_argument(
        "--sat", metavar="NAME|NORAD", default=None,
        help="which satellite of a file with several: its name (case and spaces ignored), "
             "NORAD catalogue number or international designator. Needed when FILE holds "
             "more than one satellite; of several sets of it, the latest epoch is used; "
             "sets of other satellites that cannot be read are then skipped, with one warning")


def _source_problem(shown: str, exc: TleError) -> CliError:
    """A TleError about the --tle source as a whole, as the CLI's one line."""
    from .element_errors import TleFileNotFoundError

    if isinstance(exc, TleFileNotFoundError):
        return CliError(f"--tle {shown}: no such file; give the path of a TLE or OMM file "
                        "(or '-' for standard input)")
    msg = str(exc)
    where = "" if exc.path is None else str(exc.path)
    if where and msg.startswith(where):  # 'PATH: why' or 'PATH, line 1, ...: why'
        msg = msg[len(where):].lstrip(":, ")
    return CliError(f"--tle {shown}: {msg}")


def _choose(tles, args, shown):
    from .catalogue import choose_set, satellite_labels

    try:
        return choose_set(tles, args.sat)
    except TleError as exc:
        if exc.set_number is not None or exc.line_number is not None or exc.field is not None:
            raise  # a bad set's own error: file, set, line, columns
        skipped = f" ({len(tles.errors)} sets that cannot be read were skipped)" \
            if tles.errors else ""
        held = satellite_labels(tles)
        if args.sat is not None:
            raise CliError(f"--sat {_arg(args.sat, 30)}: no such satellite in {_display(shown, 40)} "
                           f"(by name, NORAD number or designator){skipped}; it holds: "
                           f"{_few(held, 50)}") from None
        n = len({t.norad_id for t in tles})
        raise CliError(f"--tle {_display(shown, 40)} holds {n} satellites; pick one with --sat "
                       f"NAME or NORAD number: {_few(held, 45)}") from None


def _skip_warning(tles, notes, tle, then: str | None = None) -> str:
    """The one warning line for the sets skipped (and the notes of the source); ``then``:
    what goes on (default: the run with ``tle``)."""
    parts = list(notes)
    if tles.errors:
        first = tles.errors[0]
        unit = "records" if tles.format.startswith("OMM") else "sets"
        where = ", ".join(first._where()[1:])
        parts.append(f"skipped {len(tles.errors)} of {len(tles) + len(tles.errors)} {unit} "
                     f"that cannot be read (the first: {where}: {first.reason})")
    if then is None:
        then = f"the run goes on with {tle.name.strip() or '(no name)'} [{tle.norad_id}]"
    return f"{PROG}: warning: {'; '.join(parts)}; {then}\n"


def _load_norad(args):
    from .catalogue import read_tles, select_tle
    from .celestrak import FetchError, fetch_gp

    try:
        got = fetch_gp(args.norad)
    except FetchError as exc:
        raise CliError(f"--norad {args.norad}: {exc}") from None
    tle = select_tle(read_tles(got.text), args.norad)
    return tle, f"{got.describe()}, OMM (JSON)", got.url


def _load(args, stderr=None):
    """The element set chosen by --tle or --norad and --sat, a description of where it came
    from, and the source as shown in messages.  Bad sets of other satellites are skipped
    (with --sat) with one warning line on ``stderr``."""
    from .catalogue import describe_source, read_skipping

    if getattr(args, "norad", None) is not None:
        if args.sat is not None:
            raise CliError("--sat: not with --norad (the GP answer holds that one satellite)")
        return _load_norad(args)
    src = DEFAULT_TLE_PATH if args.tle is None else args.tle
    shown = "- (standard input)" if args.tle == "-" else _display(src, 40)
    try:
        tles, notes = read_skipping(src)
    except TleError as exc:
        raise _source_problem(shown, exc) from None
    tle = _choose(tles, args, shown)
    if tles.errors or notes:
        stream = sys.stderr if stderr is None else stderr
        stream.write(terminal_text(_skip_warning(tles, notes, tle).rstrip("\n")) + "\n")
        stream.flush()
    origin = ("the default TLE, rebuilt from the report's Table 6.1 (not a real TLE; the "
              "report's own is lost)" if args.tle is None else describe_source(tles))
    return tle, origin, shown


def _check_orbit(tle) -> None:
    """A TLE whose orbit passes through the Earth (a valid TLE can hold one) is refused
    here, for either propagator, by the library's own check at the edge."""
    from .orbit import check_above_earth

    try:
        check_above_earth(tle, "the TLE's orbit")
    except ValueError as exc:
        raise CliError(f"{exc}; give another TLE") from None


def _few(items: list[str], budget: int) -> str:
    """``items`` joined by commas, as many as fit in ``budget`` characters (at least one),
    then how many there are in all."""
    shown: list[str] = []
    for item in items:
        if shown and len(", ".join(shown + [item])) > budget:
            break
        shown.append(item if len(item) <= budget else item[:budget - 3] + "...")
    rest = len(items) - len(shown)
    return ", ".join(shown) + (f", ... ({len(items)} in all)" if rest else "")


# --------------------------------------------------------------------------- fetch


def _add_fetch_command(sub) -> None:
    f = sub.add_parser(
        "fetch", help="write today's OMM (JSON) of one satellite from CelesTrak's GP query",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=textwrap.fill(
            "Ask CelesTrak's GP query (gp.php?CATNR=N&FORMAT=json) for the current elements "
            "of NORAD catalogue number N and write its answer, an OMM in JSON, to FILE or to "
            "standard output. Answers are cached for 2 hours under $XDG_CACHE_HOME/cbers-srp "
            "(default ~/.cache/cbers-srp), as CelesTrak asks: no object is queried more often, "
            "not even after a failure; redirects are not followed. A call takes at most 60 s "
            "(CBERS_SRP_FETCH_TIMEOUT_S). CBERS_SRP_GP_URL replaces the base URL "
            "https://celestrak.org/NORAD/elements/gp.php.",
            79),
        epilog=f"example:\n  {PROG} fetch 44883 -o cbers4a.json\n"
               f"  {PROG} simulate --tle cbers4a.json --out results/\n"
               f"  {PROG} simulate --norad 44883 --out results/   (the same in one step)")
    f.add_argument("norad", metavar="NORAD", type=_norad_number,
                   help="NORAD catalogue number (1-999999999)")
    f.add_argument("-o", "--output", metavar="FILE", type=pathlib.Path, default=None,
                   help="write the object asked for to FILE, a regular file (replaced whole "
                        "when complete; a folder, device, FIFO or socket is refused); default: "
                        "standard output")
    f.set_defaults(func=_fetch)


def _check_output(out) -> None:
    """-o names a regular file or none yet: a folder, a device (/dev/null, /dev/full), a FIFO
    or a socket is refused and left as it is (the rename would replace it)."""
    import stat

    try:
        mode = os.stat(out).st_mode
    except FileNotFoundError:
        return
    except (OSError, ValueError) as exc:  # ValueError: a NUL in the path
        raise CliError(f"-o {_display(out)}: cannot write the file "
                       f"({getattr(exc, 'strerror', None) or exc})") from None
    for test, what in ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            raise CliError(f"-o {_display(out)}: is {what}, not a file; give the path of a "
                           "file to write (it is replaced whole)")


def _fetch(args, stdout, stderr) -> int:
    from .catalogue import read_tles, select_tle
    from .celestrak import FetchError, fetch_gp, object_json

    _need_stdout(stdout, "the answer" if args.output is None else "the summary line")
    out = args.output
    if out is not None:
        _check_output(out)  # before the query: a refused -o spends none of the 2 hours
    try:
        got = fetch_gp(args.norad)
    except FetchError as exc:
        raise CliError(f"fetch {args.norad}: {exc}") from None
    text = object_json(got.text, args.norad)  # the one object asked for: no --sat needed
    tle = select_tle(read_tles(text), args.norad)
    text = text if text.endswith("\n") else text + "\n"
    if out is None:
        _write_stdout(stdout, text, "the answer", "send stdout to a file, or use -o FILE")
        return 0
    _check_output(out)
    try:
        replace_file(out, text.encode("utf-8"))
    except OSError as exc:
        raise CliError(f"-o {_display(out)}: cannot write the file ({exc.strerror or exc})") from None
    name = terminal_text(tle.name or "(no name)")
    _write_stdout(stdout, f"{PROG} fetch: wrote {_display(out, 1000)}: {name} "
                  f"(NORAD {tle.norad_id}), epoch {tle.epoch:%Y-%m-%d %H:%M:%S} UTC, from "
                  f"{got.describe()}\n", "the summary line", f"{_display(out)} is written")
    return 0


def _time_axis(args, tle):
    """Seconds since the TLE epoch of every step, the span in s, and its description.

    Every bound is checked in float seconds before a datetime64 is formed: numpy's
    datetime64[ns] wraps silently (or overflows) beyond +-292 years."""
    epoch64 = tle.epoch_datetime64
    start64 = epoch64 if args.start is None else args.start
    if args.days is not None:
        span_s, what = args.days * 86400.0, f"{args.days:g} day(s)"
    else:
        span_s, what = args.orbits * tle.period_s, f"{args.orbits} orbit(s) of {tle.period_s / 60:.2f} min"
    n = math.floor(span_s / args.step + 1e-9)
    if n < 1:
        raise CliError(f"--step {args.step:g} s is longer than the span ({span_s:.6g} s, "
                       f"{what}); give a smaller --step or a longer span")
    if n + 1 > MAX_STEPS:
        count = f"{n + 1:,}" if n < 10 ** 15 else f"{n + 1.0:.3g}"
        raise CliError(f"{count} time steps ({what} at {args.step:g} s) is more than "
                       f"{MAX_STEPS:,}; give a larger --step or a shorter span")
    offset_s = (start64 - epoch64).astype("timedelta64[ns]").astype(np.int64) * 1e-9
    to_s = (_SUN_TO - epoch64).astype("timedelta64[ns]").astype(np.int64) * 1e-9
    if offset_s + n * args.step >= to_s:
        raise CliError(f"the span ({what} from {_iso(np.array([start64]), 's')[0]}) ends after "
                       "2100-01-01 (this program supports 1900-2100); give a shorter span or "
                       "an earlier --start")
    # The computing turns t_s back into UTC by orbit.utc_of_seconds.  Float64 seconds
    # from the epoch are up to 1e-6 s apart here, so a start at 1900-01-01 exactly can come
    # back 0.5 us before it: the first float at or after the limit is taken instead.
    from_s = (_SUN_FROM - epoch64).astype("timedelta64[ns]").astype(np.int64) * 1e-9
    while utc_of_seconds(epoch64, offset_s) < _SUN_FROM and offset_s < from_s + 1e-3:
        offset_s = float(np.nextafter(offset_s, np.inf))
    t_s = offset_s + np.arange(n + 1) * args.step
    end64 = utc_of_seconds(epoch64, t_s[-1])
    if end64 >= _SUN_TO:  # the float check above, to the nanosecond
        raise CliError(f"the span ({what} from {_iso(np.array([start64]), 's')[0]}) ends at "
                       "2100-01-01 or after (this program supports 1900-2100); give a shorter "
                       "span or an earlier --start")
    return t_s, start64, end64, span_s, what


def _prepare_out(out: pathlib.Path, force: bool):
    """Create ``out``, lock it for this run, complete a commit a killed run left half done,
    and find the earlier run's files: returns ``(lock, their names)``.  Without ``force``
    a folder that holds any is refused; the lock is released on every refusal."""
    shown = _display(out)
    if out.exists() and not out.is_dir():
        raise CliError(f"--out {shown}: is a file, not a folder; choose a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise CliError(f"--out {shown}: a part of the path is a file, not a folder; "
                       "choose another folder") from None
    except OSError as exc:
        raise CliError(f"--out {shown}: cannot create the folder ({exc.strerror}); "
                       "choose another folder") from None
    lock = FolderLock(out)
    try:
        lock.acquire()
    except FolderBusyError as exc:
        raise CliError(f"--out {_display(out, 50)} is held by another run ({exc.holder}); "
                       "wait for it or use another --out") from None
    except UnsafeLockError as exc:  # a symbolic or hard link: nothing written through it
        raise CliError(f"--out {_display(out, 50)}: {exc.strerror}") from None
    except OSError as exc:
        raise CliError(f"--out {shown}: cannot write in this folder ({exc.strerror}); "
                       "choose another folder") from None
    try:
        recover(out)  # under the lock: no other run is committing here
        remove_stale_temporaries(out)
        earlier = sorted(set(read_manifest(out) or ()) | set(OUTPUT_FILES))
        present = [n for n in earlier if os.path.lexists(out / n)]
        if present and not force:
            what = present[0] + (f" and {len(present) - 1} more" if len(present) > 1 else "")
            raise CliError(f"--out {shown} already holds results ({what}); add --force to "
                           "replace them, or choose another folder")
        with Staging(out) as st:
            st.path("write-test")  # creates (and, leaving the block, removes) a temporary file
    except OSError as exc:
        lock.release()
        raise CliError(f"--out {shown}: cannot write in this folder ({exc.strerror}); "
                       "choose another folder") from None
    except BaseException:
        lock.release()
        raise
    return lock, present


@contextlib.contextmanager
def _writing(out: pathlib.Path, name: str | None):
    """A write error (a full disk, a quota, an I/O error) as one line naming the file."""
    try:
        yield
    except OSError as exc:
        where = _display(out / name if name else out, 80)
        why = exc.strerror or type(exc).__name__
        fix = ("free some space or choose another --out"
               if exc.errno in (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC))
               else "choose another --out")
        raise CliError(f"cannot write {where}: {why}; nothing is kept; {fix}") from None


def _compute(tle, t_s, args, progress):
    """The torque table and the positions and conical shadow fraction of the eclipses, from
    one geometry pass over the whole run (one SGP4 call per epoch; an SGP4 failure names the
    run's first failing index and count, as the library does)."""
    from .srp import DEFAULT_CHUNK_SIZE, TORQUE_HISTORY_INCLUDE
    from .torque_table import run_torques

    progress.start("computing the torque")
    with warnings.catch_warnings():
        # Said once, as one line, before the run (main): not once per chunk.
        warnings.simplefilter("ignore", PropagationRangeWarning)
        hist, kept = run_torques(tle, t_s, TORQUE_HISTORY_INCLUDE, propagator=args.propagator,
                                 shadow="conical", shadow_in_torque=not args.no_shadow,
                                 chunk_size=args.chunk_size or DEFAULT_CHUNK_SIZE,
                                 keep=("r_km", "r_sun_km", "shadow", "body_frame"),
                                 progress=progress.update)
    return hist, kept["r_km"], kept["r_sun_km"], kept["shadow"], kept["body_frame"]


def _momentum(hist, body_frame, tle, args):
    """The momentum table (momentum.csv), the summary's momentum rows and a note."""
    from . import budget, momentum

    torques = momentum.torques_from_table(hist, ("", "fk_"))
    t_s = hist["t_s"].to_numpy()
    table = momentum.momentum_table(t_s, torques, body_frame)
    rows, note = budget.summary_keys(t_s, torques, body_frame,
                                     np.radians(hist["arg_latitude_deg"].to_numpy()),
                                     tle.period_s, args.propagator)
    return table, rows, note


def _write_momentum_csv(st, table, t_utc, progress):
    _write_rows(st, "momentum.csv", table.columns, table.to_numpy(), t_utc, progress)


def _write_torque_csv(st, hist, progress):
    from .srp import TORQUE_HISTORY_COLUMNS

    if tuple(hist.columns) != TORQUE_HISTORY_COLUMNS:  # pragma: no cover - a bug
        raise AssertionError("the torque table's columns are not TORQUE_HISTORY_COLUMNS")
    # the table's own (N, ncol) view, no copy
    _write_rows(st, "torque.csv", TORQUE_HISTORY_COLUMNS, hist.to_numpy(), hist.index.to_numpy(),
                progress)


def _write_rows(st, name, columns, block, t_utc, progress):
    """``time_utc`` then ``columns``, one row of ``block`` per time, numbers as ``repr``."""
    unit = _time_unit(t_utc)
    n = len(block)
    progress.start(f"writing {name}")
    with st.open(name) as f:
        f.write(",".join(("time_utc",) + tuple(columns)) + "\n")
        for i0 in range(0, n, _CSV_ROWS_PER_WRITE):
            i1 = min(i0 + _CSV_ROWS_PER_WRITE, n)
            times = _iso(t_utc[i0:i1], unit).tolist()
            rows = block[i0:i1].tolist()
            f.write("".join(f"{t},{','.join(map(repr, row))}\n" for t, row in zip(times, rows, strict=True)))
            progress.update(i1 / n)


def _cell(x) -> str:
    if isinstance(x, (float, np.floating)):
        return "" if math.isnan(x) else repr(float(x))
    if isinstance(x, (np.integer,)):
        return str(int(x))
    return str(x)


def _write_key_value(st, name, rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(("key", "value"))
    for k, v in rows:
        # Text from the input (the name, the designator, the source) is no formula.
        w.writerow((k, csv_cell(v) if isinstance(v, str) else _cell(v)))
    with st.open(name) as f:
        f.write(buf.getvalue())


def _write_eclipses(st, ecl):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    cols = list(ecl.columns)
    w.writerow(cols)
    conv = {}
    for c in cols:
        v = ecl[c].to_numpy()
        if v.dtype.kind == "M":
            conv[c] = [str(x) for x in np.where(np.isnat(v), "", _iso(v, "ms"))]
        else:
            conv[c] = [_cell(x) for x in v.astype(float)]
    for i in range(len(ecl)):
        w.writerow([conv[c][i] for c in cols])
    with st.open("eclipses.csv") as f:
        f.write(buf.getvalue())


def _write_figures(st, hist, r_sat, t_utc, tle, span_text, progress, wheels):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plotting
    from .coastlines import load_coastlines
    from .groundtrack import subsatellite_points

    stride = max(1, math.ceil(len(hist) / MAX_PLOT_POINTS))
    h = hist.iloc[::stride]
    r = r_sat[::stride]
    name = tle.name.strip() or f"NORAD {tle.norad_id}"
    models = ("fk", "facet")
    progress.start("drawing the figures")

    def fig_of(obj):
        return obj if hasattr(obj, "savefig") else obj.figure

    def make(key):
        if key == "torque_components_time.png":
            return plotting.plot_torque_components(
                h, models=models, x="t_s", title=f"{name}: SRP torque over {span_text}")
        if key == "torque_components_true_anomaly.png":
            return plotting.plot_torque_components(
                h, models=models, x="true_anomaly_deg",
                title=f"{name}: SRP torque against true anomaly")
        if key == "torque_norm.png":
            return plotting.plot_torque_norm(h, models=models, title=f"{name}: |N| over {span_text}")
        if key == "shadow_torque.png":
            return plotting.plot_shadow_and_torque(h, title=f"{name}: Earth's shadow and |N|")
        if key == "ground_track.png":
            lat, lon = subsatellite_points(r, t_utc[::stride])
            return plotting.plot_ground_track(lat, lon, load_coastlines(nan_separated=True),
                                              title=f"{name}: ground track over {span_text}")
        if key == "orbit_3d.png":
            return plotting.plot_orbit_3d(r, title=f"{name}: orbit (TEME) over {span_text}")
        if key == "wheel_momentum.png":
            return plotting.plot_wheel_momentum(
                wheels.iloc[::stride], {"": "facet model", "fk_": "Fuming & Kuga"},
                title=f"{name}: reaction-wheel momentum over {span_text}")
        raise AssertionError(key)  # pragma: no cover

    for k, key in enumerate(FIGURES, start=1):
        with warnings.catch_warnings():
            # A name in a script the font lacks is drawn with boxes for those characters;
            # matplotlib's warning would be a two-line message of its own on stderr.
            warnings.filterwarnings("ignore", r"Glyph \d+ .* missing from font", UserWarning)
            fig = fig_of(make(key))
            try:
                fig.savefig(st.path(key), format="png", dpi=110)
            finally:
                plt.close(fig)
        progress.update(k / len(FIGURES))


# --------------------------------------------------------------------------- simulate


def _simulate(args, stdout, stderr) -> int:
    args.committed = False
    _need_stdout(stdout, "the run's summary")
    tle, origin, _ = _load(args, stderr)
    _check_orbit(tle)
    t_s, start64, end64, span_s, what = _time_axis(args, tle)
    lock, earlier = _prepare_out(args.out, args.force)
    try:
        return _simulate_locked(args, stdout, stderr, tle, origin, t_s, start64, span_s, what,
                                earlier)
    finally:
        lock.release()


def _simulate_locked(args, stdout, stderr, tle, origin, t_s, start64, span_s, what, earlier):
    """The run, once ``args.out`` is locked: compute, write, print the summary, commit."""
    from .bookconfig import is_cbers4a
    from .shadow import eclipse_intervals

    far = max(abs(t_s[0]), abs(t_s[-1])) / 86400.0
    if far > MAX_SPAN_DAYS:
        stderr.write(f"{PROG}: warning: the span reaches {far:.1f} days from the TLE epoch "
                     f"(more than {MAX_SPAN_DAYS:g} days): one TLE describes the orbit poorly "
                     "that far; the run goes on\n")
        stderr.flush()

    progress = _Progress(stderr, args.progress, t_s.size)
    hist, r_sat, r_sun, frac, body_frame = _compute(tle, t_s, args, progress)
    t_utc = hist.index.to_numpy()
    wheels, momentum_rows, momentum_note = _momentum(hist, body_frame, tle, args)
    del body_frame
    ecl = eclipse_intervals(t_utc, frac, r_sat_km=r_sat, r_sun_km=r_sun, model="conical")
    stats = _run_stats(hist, frac, ecl)
    name = tle.name.strip() or "(no name)"
    cbers = is_cbers4a(tle)
    rows = _summary_rows(args, tle, origin, name, cbers, start64, t_utc, span_s, stats)
    rows += momentum_rows
    stats["momentum"] = (dict(momentum_rows), momentum_note)

    span_text = _fmt_span(float(t_s[-1] - t_s[0]))
    out_dir = args.out
    with Staging(out_dir) as st:
        with _writing(out_dir, "torque.csv"):
            _write_torque_csv(st, hist, progress)
        with _writing(out_dir, "momentum.csv"):
            _write_momentum_csv(st, wheels, t_utc, progress)
        with _writing(out_dir, "orbit_summary.csv"):
            _write_key_value(st, "orbit_summary.csv", rows)
        with _writing(out_dir, "eclipses.csv"):
            _write_eclipses(st, ecl)
        if not args.no_figures:
            with _writing(out_dir, None):
                _write_figures(st, hist, r_sat, t_utc, tle, span_text, progress, wheels)
        # Everything that can fail comes before the commit: the files flushed to disk, then
        # the summary on stdout.  Only then do the files appear (and the earlier run's go).
        with _writing(out_dir, None):
            removed = st.prepare(replaces=earlier, manifest={
                "program": PROG, "version": __version__, "command": "simulate",
                "satellite": name, "norad_id": tle.norad_id,
                "written_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")})
        lines = _summary_lines(args, tle, origin, name, cbers, start64, t_utc, what, stats, ecl,
                               st.names, removed)
        _write_stdout(stdout, "".join(terminal_text(line) + "\n" for line in lines), "the summary",
                      f"nothing is kept in {_display(out_dir)}; send stdout to a file or /dev/null")
        try:
            st.commit()  # a signal that comes now takes effect when it is done
        finally:
            args.committed = st.committed
    return 0


def _run_stats(hist, frac, ecl) -> dict:
    """The run's statistics for the summary: shadow shares, |N| of both models, eclipses."""
    umbra = ecl["umbra_s"].to_numpy()
    complete = ecl["shadow_s"].notna().to_numpy()
    full_umbra = umbra[complete & np.isfinite(umbra) & (umbra > 0)]
    return {
        "n": len(hist),
        "shadow_share": float(np.mean(frac < 1.0)), "umbra_share": float(np.mean(frac <= 0.0)),
        "n_norm": hist["N_norm_Nm"].to_numpy(), "fk_norm": hist["fk_N_norm_Nm"].to_numpy(),
        "complete": complete, "full_umbra": full_umbra,
        "mean_umbra_s": float(full_umbra.mean()) if full_umbra.size else float("nan"),
    }


def _summary_rows(args, tle, origin, name, cbers, start64, t_utc, span_s, s) -> list:
    """The ``key,value`` rows of orbit_summary.csv (README, "The command line")."""
    from .orbit import KeplerOrbit

    n_norm, fk_norm = s["n_norm"], s["fk_norm"]
    rows = [
        ("satellite", name), ("norad_id", tle.norad_id),
        ("intl_designator", tle.intl_designator),
        ("epoch_utc", f"{tle.epoch:%Y-%m-%dT%H:%M:%S.%f}Z"),
        ("tle_line1", tle.line1 or ""), ("tle_line2", tle.line2 or ""), ("tle_source", origin),
        ("elements_format", tle.source_format),
        ("cbers4a_models_apply", cbers),
        ("start_utc", _iso(np.array([start64]), "ms")[0]),
        ("end_utc", _iso(np.array([t_utc[-1]]), "ms")[0]),
        ("step_s", float(args.step)), ("span_s", float(span_s)), ("n_rows", s["n"]),
        ("propagator", args.propagator), ("shadow_in_torque", "none" if args.no_shadow else "conical"),
    ]
    rows += [(k, float(v)) for k, v in KeplerOrbit.from_tle(tle).summary().items()]
    rows += [
        ("shadow_share_of_steps", s["shadow_share"]), ("umbra_share_of_steps", s["umbra_share"]),
        ("facet_N_norm_peak_Nm", float(n_norm.max())), ("facet_N_norm_mean_Nm", float(n_norm.mean())),
        ("fk_N_norm_peak_Nm", float(fk_norm.max())), ("fk_N_norm_mean_Nm", float(fk_norm.mean())),
        ("eclipses", len(s["complete"])), ("complete_eclipses", int(s["complete"].sum())),
        ("mean_umbra_s", s["mean_umbra_s"]),
    ]
    return rows


def _summary_lines(args, tle, origin, name, cbers, start64, t_utc, what, s, ecl, written,
                   removed) -> list[str]:
    """The run's summary on stdout (README, "The command line")."""
    n_norm, fk_norm, full_umbra = s["n_norm"], s["fk_norm"], s["full_umbra"]
    out = [
        f"{PROG} simulate: {name} (NORAD {tle.norad_id}, {tle.intl_designator})",
        f"  TLE:        {origin}",
        f"  epoch:      {tle.epoch:%Y-%m-%d %H:%M:%S} UTC",
        f"  span:       {_iso(np.array([start64]), 'ms')[0]} to "
        f"{_iso(np.array([t_utc[-1]]), 'ms')[0]} ({what})",
        f"  steps:      {s['n']:,} rows every {args.step:g} s; propagator {args.propagator}; "
        f"shadow in the torque: {'none (--no-shadow)' if args.no_shadow else 'conical'}",
        f"  shadow:     {100 * s['shadow_share']:.1f} % of the steps in Earth's shadow, "
        f"{100 * s['umbra_share']:.1f} % in umbra"
        + (" (geometry only: the torque ignores it)" if args.no_shadow else ""),
        f"  |N| facet:  peak {n_norm.max():.3e} N m, mean {n_norm.mean():.3e} N m",
        f"  |N| FK:     peak {fk_norm.max():.3e} N m, mean {fk_norm.mean():.3e} N m "
        "(Fuming & Kuga, Eq. 5.12-5.14)",
    ]
    if len(ecl):
        mu = (f"mean umbra {s['mean_umbra_s']:.1f} s ({s['mean_umbra_s'] / 60:.2f} min) over "
              f"{full_umbra.size} complete" if full_umbra.size else "none complete in the span")
        out.append(f"  eclipses:   {len(ecl)} ({int(s['complete'].sum())} complete); {mu}")
    else:
        out.append("  eclipses:   none in the span")
    out.append(_momentum_line(*s["momentum"]))
    out.append(f"  wrote:      {len(written)} files to {_printable(str(args.out))}: "
               f"{', '.join(written)}")
    if removed:
        out.append(f"  replaced:   the earlier run's results (--force); removed its "
                   f"{len(removed)} other file(s): {', '.join(removed)}")
    if not cbers:
        out.append(f"note: {name} (NORAD {tle.norad_id}) is not CBERS-4A (NORAD 44883): the "
                   "Fuming-Kuga model and the CBERS-4A facet model hold only for CBERS-4A; the "
                   "torques above are CBERS-4A's on this orbit")
    return out


def _momentum_line(m: dict, note) -> str:
    """The summary's momentum line: the secular build-up per orbit and when it fills wheels
    of the assumed capacity (cbers_srp.momentum.WHEEL_CAPACITY_SOURCE)."""
    if note:
        return (f"  momentum:   {note}; the per-orbit keys are empty; peak |h| facet "
                f"{m['facet_peak_wheel_Nms']:.3g} N m s, FK {m['fk_peak_wheel_Nms']:.3g} N m s")
    fill = m["facet_time_to_capacity_secular_s"]
    full = f"full in {fill / 3600:.3g} h" if math.isfinite(fill) else "never full"
    return (f"  momentum:   facets {m['facet_impulse_per_orbit_Nms']:.3g} N m s per orbit "
            f"(secular, {m['momentum_orbits']} orbit(s)), FK {m['fk_impulse_per_orbit_Nms']:.3g}; "
            f"wheels of {m['wheel_capacity_Nms']:g} N m s (assumed) {full}")


# --------------------------------------------------------------------------- stdout


def _need_stdout(stdout, what: str) -> None:
    """Refuse at once to start with stdout closed (``>&-``): ``what`` could not be written."""
    if stdout is None:
        raise CliError(f"stdout is closed, so {what} cannot be written; run it with stdout "
                       "open (send it to a file or /dev/null to keep it quiet)")


def _write_stdout(stdout, text: str, what: str, then: str) -> None:
    """Write and flush ``text`` on stdout, or raise a :class:`CliError` saying ``then`` (what
    follows for the user): stdout on a full device, a closed pipe, a closed stream."""
    try:
        stdout.write(_printable(text))
        stdout.flush()
    except (OSError, ValueError) as exc:  # ValueError: I/O on a closed file
        _silence(stdout)
        why = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
        raise CliError(f"cannot write {what} to stdout ({why}); {then}") from None


def _silence(stream) -> None:
    """After a failed write to the process's own stdout, point it at /dev/null: its
    buffer still holds the text, and Python's flush at exit would fail again (a second
    message, exit status 120)."""
    if stream is None or stream not in (sys.stdout, sys.__stdout__):
        return
    try:
        fd = stream.fileno()
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, fd)
        os.close(null)
    except (OSError, ValueError, AttributeError):
        pass


# --------------------------------------------------------------------------- entry point


class _Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, turned into an exception so that temporary files are removed."""

    def __init__(self, signum=None):
        super().__init__()
        self.signum = signum


def _on_terminate(signum, frame):
    raise _Terminated(signum)


# How each signal ends a run: the words on stderr and the exit status (128 + the signal).
_STOPS = {signal.SIGINT: ("interrupted", 130)}
for _name, _words in (("SIGTERM", "terminated (SIGTERM)"), ("SIGHUP", "hung up (SIGHUP)")):
    if hasattr(signal, _name):
        _STOPS[getattr(signal, _name)] = (_words, 128 + getattr(signal, _name))


class _Quiet:
    """stderr that never raises: closed (``2>&-``: ``sys.stderr`` is None), full or gone,
    a warning or an error line is lost rather than turned into a traceback."""

    def __init__(self, stream):
        self.stream = stream

    def write(self, text):
        if self.stream is not None:
            with contextlib.suppress(OSError, ValueError):
                self.stream.write(_printable(text))

    def flush(self):
        if self.stream is not None:
            with contextlib.suppress(OSError, ValueError):
                self.stream.flush()

    def isatty(self):
        try:
            return bool(self.stream.isatty())
        except (AttributeError, OSError, ValueError):
            return False


MAX_LINE = 199
"""Longest error line on stderr (issue 14: under 200 characters)."""


def _error_line(stderr, message) -> int:
    text = _one_line(message)
    if isinstance(message, TleError) and message.path is not None:
        # The file's path, cut to its end: to 40 characters, or to what the line has room for.
        full = str(message.path)
        room = MAX_LINE - len(f"{PROG}: error: ") - (len(text) - len(full))
        text = text.replace(full, _display(message.path, max(20, min(40, room))), 1)
    # A name or a value from the input may hold controls (ESC, CR): shown as escapes.
    line = f"{PROG}: error: {terminal_text(text)}"
    if len(line) > MAX_LINE:  # a library's message with long values: keep both ends
        line = line[:120] + " ... " + line[len(line) - (MAX_LINE - 125):]
    _end_progress_line(stderr)
    stderr.write(line + "\n")
    stderr.flush()
    return 2


# --------------------------------------------------------------------------- screen

MAX_JOBS = 256
"""Most --jobs of ``screen`` (each is a process; more than the cores only share them)."""

_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")  # a spreadsheet reads these as a formula


def _jobs(text: str) -> int:
    return _whole(text, MAX_JOBS, "more processes than make sense")


def _add_screen_command(sub) -> None:
    s = sub.add_parser(
        "screen", help="screen a catalogue: one CSV row per satellite (SRP torque peak, mean, "
                       "impulse per orbit, sunlit fraction)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=textwrap.fill(
            "Propagate every element set of CATALOGUE (TLE or OMM) on one UTC time grid "
            "(SGP4, 256 satellites at a time) and reduce each satellite's solar-radiation-"
            "pressure torque (the CBERS-4A facet model, conical shadow) to one CSV row: "
            "norad_id, name, period_min, peak_torque_Nm, mean_torque_Nm (|N| over the grid), "
            "impulse_per_orbit_Nms (the inertial angular impulse over the span per orbital "
            "period), sunlit_fraction, and a note where SGP4 fails for that satellite. "
            "Element sets that cannot be read are skipped with one warning line. The rows "
            "are the same bit for bit whatever --jobs.", 79),
        epilog=f"example:\n  {PROG} screen active.tle --days 1 --step 60 -o screen.csv")
    s.add_argument("catalogue", metavar="CATALOGUE",
                   help="a TLE or OMM file of one or many satellites ('-' for standard input)")
    s.add_argument("--days", metavar="D", type=_positive_days, default=1.0,
                   help="the span of the grid in days (default 1)")
    s.add_argument("--step", metavar="SECONDS", type=_positive_seconds, default=60.0,
                   help="the grid's step (default 60)")
    s.add_argument("--start", metavar="UTC", type=_utc_time, default=None,
                   help="the grid's first time, ISO 8601 (default: the newest epoch of the "
                        "catalogue)")
    s.add_argument("--jobs", metavar="N", type=_jobs, default=None,
                   help="processes that share the satellites (default: the cores this "
                        "process may use)")
    s.add_argument("-o", "--output", metavar="FILE", type=pathlib.Path, default=None,
                   help="write the CSV to FILE (replaced whole when complete); default: "
                        "standard output")
    s.set_defaults(func=_screen)


def _csv_text(x: str) -> str:
    """A text cell a spreadsheet shows as text (OWASP's advice on CSV injection)."""
    return "'" + x if x.startswith(_FORMULA_START) else x


def _screen(args, stdout, stderr) -> int:
    from .catalogue import read_skipping
    from .screen import screen

    _need_stdout(stdout, "the table" if args.output is None else "the summary line")
    shown = "- (standard input)" if args.catalogue == "-" else _display(args.catalogue, 40)
    try:
        tles, notes = read_skipping(args.catalogue)
    except TleError as exc:
        raise CliError(_source_problem(shown, exc).args[0].replace("--tle ", "", 1)) from None
    if tles.errors or notes:
        stderr.write(_skip_warning(tles, notes, None, f"screening the {len(tles)} others"))
        stderr.flush()
    from concurrent.futures.process import BrokenProcessPool

    from .screen import PoolStoppedError

    try:
        with warnings.catch_warnings():
            # Each set's distance from its epoch is the grid's choice: not one line each.
            warnings.simplefilter("ignore", PropagationRangeWarning)
            table = screen(list(tles), args.days, args.step, start=args.start, jobs=args.jobs)
    except ValueError as exc:  # the span, checked against the step (screen_times)
        msg = str(exc)
        raise CliError("--" + msg if msg.startswith(("days:", "start:")) else msg) from None
    except BrokenProcessPool:
        raise CliError("a process of the pool ended before its satellites were screened "
                       "(killed, or out of memory); nothing written; run again, or with "
                       "--jobs 1") from None
    except PoolStoppedError as exc:
        raise CliError(f"{exc}; nothing written") from None
    for c in ("name", "note"):
        table[c] = [_csv_text(_printable(x)) for x in table[c]]
    text = table.to_csv(index=False, lineterminator="\n")
    if args.output is None:
        _write_stdout(stdout, text, "the table", "send stdout to a file, or use -o FILE")
        return 0
    try:
        replace_file(args.output, text.encode("utf-8"))
    except OSError as exc:
        raise CliError(f"-o {_display(args.output)}: cannot write the file "
                       f"({exc.strerror or exc})") from None
    _write_stdout(stdout, f"{PROG} screen: wrote {args.output}: {len(table)} satellites, "
                  f"{int(table['note'].eq('').sum())} screened\n", "the summary line",
                  f"{_display(args.output)} is written")
    return 0


def main(argv=None, stdout=None, stderr=None) -> int:
    """Run ``cbers-srp`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status:
    0 done, 2 a mistake in the input or the environment (one line on stderr), 130/143/129
    interrupted by SIGINT/SIGTERM/SIGHUP."""
    stdout = sys.stdout if stdout is None else stdout
    stderr = _Quiet(sys.stderr if stderr is None else stderr)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except CliError as exc:
        return _error_line(stderr, exc)
    except SystemExit as exc:  # --help, --version (printed by _Parser._print_message)
        return exc.code if isinstance(exc.code, int) else 0

    old_handlers = {}
    for signum in _STOPS:
        if signum == signal.SIGINT:
            continue  # Python's own: KeyboardInterrupt
        with contextlib.suppress(ValueError, OSError):  # not the main thread
            old_handlers[signum] = signal.signal(signum, _on_terminate)
    try:
        return args.func(args, stdout, stderr)
    except (CliError, TleError, PropagationError) as exc:
        return _error_line(stderr, exc)
    except OSError as exc:
        where = f"{_display(exc.filename)}: " if getattr(exc, "filename", None) else ""
        return _error_line(stderr, f"{where}{exc.strerror or exc}")
    except KeyboardInterrupt as exc:
        signum = exc.signum if isinstance(exc, _Terminated) else signal.SIGINT
        why, status = _STOPS.get(signum, ("interrupted", 130))
        target = getattr(args, "out", None) or getattr(args, "output", None)  # simulate, screen
        out = _display(target or "")
        _end_progress_line(stderr)
        if getattr(args, "committed", False):  # the signal came during the commit: it waited
            stderr.write(f"{PROG}: {why} after the results were complete; they are in {out}\n")
        elif target is None:
            stderr.write(f"{PROG}: {why}; nothing was written\n")
        else:
            stderr.write(f"{PROG}: {why}; no partial file left in {out} "
                         "(the run's temporary files are removed)\n")
        stderr.flush()
        return status
    finally:
        _end_progress_line(stderr)
        for signum, old in old_handlers.items():
            signal.signal(signum, old)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
