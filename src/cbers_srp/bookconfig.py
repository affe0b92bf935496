"""Which orbital elements the book (and every notebook) is built for.

The choice comes from environment variables, which ``make book TLE=... SAT=... NORAD=...``
sets and which a reader can set before opening JupyterLab (``make lab TLE=...``) or in a
notebook's first cell (``os.environ["CBERS_SRP_TLE"] = "my.tle"``):

``CBERS_SRP_TLE``
    Path of an element file: a TLE, or a CCSDS OMM in JSON, CSV, XML or KVN (told apart by
    content; gzip is unpacked).  Empty or unset: the TLE rebuilt from the report's
    Table 6.1 (the report's own TLE is lost).
``CBERS_SRP_SAT``
    Satellite name or NORAD number, to pick one set from a file with several.
    Empty: the file must hold one satellite; its latest set is used.
``CBERS_SRP_NORAD``
    A NORAD catalogue number: today's elements from CelesTrak's GP query
    (:mod:`cbers_srp.celestrak`, cached for 2 hours), instead of ``CBERS_SRP_TLE``.  The
    first call stores the path of the answer it used in ``CBERS_SRP_GP_ANSWER``; the
    notebooks that a build then runs inherit it and read that very answer, so every chapter
    is built for the same elements even if the cache is refreshed meanwhile.
``CBERS_SRP_FAST``
    Non-empty: fewer orbits and coarser steps (the test suite uses it).
"""

from __future__ import annotations

import os
from pathlib import Path

from . import tle as _tle

__all__ = ["CBERS4A_NORAD_ID", "tle_path", "norad", "book_tle", "is_default", "is_cbers4a",
           "fast_mode", "describe", "built_for"]

CBERS4A_NORAD_ID = 44883


def tle_path() -> Path | None:
    """The element file of ``CBERS_SRP_TLE``, made absolute (None when unset)."""
    p = os.environ.get("CBERS_SRP_TLE", "").strip()
    if not p:
        return None
    if p == "-":
        raise ValueError("CBERS_SRP_TLE: '-' (standard input) cannot feed every notebook of "
                         "the book; give a file")
    path = Path(p).expanduser()
    if not path.is_absolute():
        # make book runs from the repository root, notebooks from notebooks/:
        # a relative path is taken from the repository root first.
        root = Path(__file__).resolve().parents[2]
        path = root / path if (root / path).exists() else path.resolve()
    return path


def norad() -> int | None:
    """The NORAD number of ``CBERS_SRP_NORAD`` (None when unset)."""
    from .celestrak import parse_norad

    raw = os.environ.get("CBERS_SRP_NORAD", "").strip()
    if not raw:
        return None
    try:
        return parse_norad(raw)
    except ValueError:
        raise ValueError(f"CBERS_SRP_NORAD (make book NORAD=...): expected a NORAD catalogue "
                         f"number 1-999999999, got {raw!r}") from None


def _fetched():
    """The GP answer of ``CBERS_SRP_NORAD``: the one this build started with, else fetched."""
    from .celestrak import fetch_gp, gp_url, load_answer

    pinned = os.environ.get("CBERS_SRP_GP_ANSWER", "").strip()
    if pinned:
        got = load_answer(pinned)
        if got.url == gp_url(norad()):
            return got
    got = fetch_gp(norad())
    os.environ["CBERS_SRP_GP_ANSWER"] = str(got.path)
    return got


def book_tle() -> _tle.Tle:
    """The element set chosen by ``CBERS_SRP_TLE`` / ``CBERS_SRP_SAT`` or ``CBERS_SRP_NORAD``
    (default: the TLE rebuilt from Table 6.1)."""
    sat = os.environ.get("CBERS_SRP_SAT", "").strip() or None
    n = norad()
    if n is not None:
        if tle_path() is not None:
            raise ValueError("CBERS_SRP_NORAD and CBERS_SRP_TLE are both set (make book NORAD= "
                             "and TLE=): give one of them")
        return _tle.select_tle(_tle.read_tles(_fetched().text), n)
    return _tle.load_tle(tle_path(), sat)


def is_default() -> bool:
    """True when the book is built for the default TLE rebuilt from Table 6.1."""
    return tle_path() is None and not os.environ.get("CBERS_SRP_NORAD", "").strip()


def is_cbers4a(t: _tle.Tle) -> bool:
    """True when the elements are CBERS-4A's (NORAD 44883): the models of Fuming & Kuga
    and the CBERS-4A facet model hold only for it."""
    return t.norad_id == CBERS4A_NORAD_ID


def fast_mode() -> bool:
    return bool(os.environ.get("CBERS_SRP_FAST", "").strip())


def _origin(t: _tle.Tle) -> str:
    if norad() is not None:
        return _fetched().describe() + ", an OMM (JSON)"
    src = tle_path()
    if src is None:
        return "the TLE rebuilt from the report's Table 6.1 (the report's own TLE is lost)"
    fmt = t.source_format or "TLE"
    kind = "TLE" if fmt == "TLE" else f"OMM ({fmt.split()[-1]})"
    return f"the {kind} file {src.name}"      # its name: a page names no folder of the builder's disk


def describe(t: _tle.Tle) -> str:
    """One line naming the satellite, NORAD number, epoch and where the elements came from,
    in which format (TLE, or OMM in JSON, CSV, XML or KVN)."""
    return (f"{t.name.strip() or 'unnamed'} (NORAD {t.norad_id}), "
            f"epoch {t.epoch:%Y-%m-%d %H:%M:%S} UTC, from {_origin(t)}")


def built_for(t: _tle.Tle) -> str:
    """The Markdown line each chapter opens with: which elements it was built for and, when
    the satellite is not CBERS-4A, the warning that the CBERS-4A models do not hold for it."""
    line = f"Built for {describe(t)}."
    if not is_cbers4a(t):
        line += ("\n\n**These elements are not CBERS-4A's.** The Fuming & Kuga torque model "
                 "(Eq. 5.12-5.14) and the CBERS-4A facet model hold only for CBERS-4A; where "
                 "this book applies them to this orbit it shows the geometry, not this "
                 "satellite's torque.")
    return line
