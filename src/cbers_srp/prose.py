"""Numbers, units and words for the book's sentences: one way to write each, and words
chosen from the numbers.

Every number a chapter states is computed when the book builds (GUIDE.md); these
helpers turn a computed value into the text a sentence shows, the same way on every page,
and choose the words that a value supports:

- :func:`num`, :func:`fixed`, :func:`qty`, :func:`pct`, :func:`duration`, :func:`hms`,
  :func:`utc`, :func:`date`: a number, a quantity with its unit, a time;
- :func:`number_word`, :func:`count`, :func:`times`, :func:`join`: small counts in words;
- :func:`factor`, :func:`orders_of_magnitude`: how two values compare, in words that
  match the ratio (0.17 is "about a sixth of", never "an order of magnitude below");
- :func:`claim` and :class:`ClaimError`: a sentence with fixed wording, checked in the
  build: it raises when the claim is false for the satellite at hand;
- :func:`glue`: hand formatted texts to the page (myst-nb ``glue``), refusing NaN and
  ``None``; :func:`satellite`: the satellite's name as a sentence writes it;
- :func:`myst_text` (from :mod:`cbers_srp.textsafe`): a name or any text from the elements
  as MyST inline text, shown literally (never parsed as Markdown, a role, math or HTML);
  every name that enters a page's Markdown goes through it.

Every function refuses NaN, infinities and NaT with a ``ValueError`` naming the
argument: a page never shows ``nan``.  Negative numbers use the minus sign U+2212,
powers of ten Unicode superscripts (``4.64 × 10⁻⁴``), so no math markup is needed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable

import numpy as np

from ._validate import finite_array, finite_float
from .textsafe import myst_text

__all__ = [
    "MINUS", "ClaimError", "num", "fixed", "sci", "qty", "pct", "duration", "hms", "utc",
    "date", "number_word", "count", "times", "join", "factor", "orders_of_magnitude",
    "claim", "glue", "check_text", "satellite", "sgp4_stop", "myst_text", "noise_free",
    "significant",
]

MINUS = "\u2212"
_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine",
          "ten", "eleven", "twelve")
_FRACTIONS = {2: "half", 3: "a third", 4: "a quarter", 5: "a fifth", 6: "a sixth",
              7: "a seventh", 8: "an eighth", 9: "a ninth", 10: "a tenth"}
# What a page must never show (the book's page checks look for the same words).
_BAD_TEXT = re.compile(r"\b(nan|NaN|NaT|None|inf)\b")


class ClaimError(AssertionError):
    """A sentence of the book is false for the TLE the book is being built for."""


def _finite(x, name: str) -> float:
    return finite_float(x, name)      # a page never shows NaN or an infinity


def _minus(text: str) -> str:
    return text.replace("-", MINUS)


def _positive_int(n, name: str) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"{name}: expected a positive whole number, got {n!r}")
    return int(n)


def _group(digits: str) -> str:
    """Thousands separators for the integer part of 10,000 and more (5831 stays 5831)."""
    head, dot, tail = digits.partition(".")
    if len(head) > 4:
        head = f"{int(head):,}"
    return head + dot + tail


def sci(x, sig: int = 3) -> str:
    """``x`` in scientific notation with ``sig`` significant figures: ``4.64 × 10⁻⁴``."""
    v = _finite(x, "x")
    sig = _positive_int(sig, "sig")
    if v == 0.0:
        return "0"
    mant, exp = f"{v:.{sig - 1}e}".split("e")
    power = f"10{str(int(exp)).translate(_SUPERSCRIPT)}"
    return _minus(mant) + " × " + power


def num(x, sig: int = 3, *, sci_below: float = 1e-3, sci_from: float = 1e6) -> str:
    """``x`` rounded to ``sig`` significant figures, as a page shows it.

    Plain notation for ``sci_below <= |x| < sci_from`` (``33.9``, ``0.17``, ``5832``,
    ``12,345``), scientific otherwise (``4.64 × 10⁻⁴``).  Integers with more digits than
    ``sig`` keep their digits rounded to ``sig`` figures (``5831.8`` with ``sig=3`` is
    ``5830``).  Zero, and a value that rounds to zero, is ``0`` (never ``-0.0``).
    """
    v = _finite(x, "x")
    sig = _positive_int(sig, "sig")
    if v == 0.0:
        return "0"
    a = abs(v)
    if a < sci_below or a >= sci_from:
        return sci(v, sig)
    exp = math.floor(math.log10(a))
    decimals = sig - 1 - exp
    rounded = round(v, decimals)
    if rounded != 0 and math.floor(math.log10(abs(rounded))) > exp:   # 9.996 -> 10.0
        decimals -= 1
        rounded = round(v, decimals)
    text = f"{abs(rounded):.{max(decimals, 0)}f}"
    text = _group(text)
    return (MINUS if rounded < 0 else "") + text


def fixed(x, decimals: int = 1) -> str:
    """``x`` with a fixed number of decimals (``34.24``), for numbers shown side by side;
    ``-0.0`` becomes ``0.0``."""
    v = _finite(x, "x")
    if isinstance(decimals, bool) or not isinstance(decimals, (int, np.integer)) or decimals < 0:
        raise ValueError(f"decimals: expected a whole number >= 0, got {decimals!r}")
    text = f"{v:.{int(decimals)}f}"
    if float(text) == 0.0:
        text = text.lstrip("-")
    return _minus(_group(text))


def qty(x, unit: str, sig: int = 3, *, decimals: int | None = None) -> str:
    """A value with its unit: ``qty(33.91, "min")`` is ``33.9 min``; degrees and the
    prime units attach without a space (``24.2°``).  ``decimals`` gives fixed decimals
    instead of significant figures."""
    if not isinstance(unit, str):
        raise ValueError(f"unit: expected a string, got {unit!r}")
    text = fixed(x, decimals) if decimals is not None else num(x, sig)
    if unit in ("°", "′", "″", ""):
        return text + unit
    return f"{text} {unit}"


def pct(fraction, sig: int = 2, *, decimals: int | None = None) -> str:
    """A fraction as a percentage: ``pct(0.352)`` is ``35 %``, ``pct(0.352, 3)`` ``35.2 %``."""
    return qty(100.0 * _finite(fraction, "fraction"), "%", sig, decimals=decimals)


def duration(seconds, sig: int = 3) -> str:
    """A length of time in the unit that reads best: ``11.8 s``, ``33.9 min``,
    ``5.20 h``, ``12.3 days`` (seconds below 100 s, minutes below 100 min, hours below
    48 h)."""
    s = _finite(seconds, "seconds")
    a = abs(s)
    if a < 100.0:
        return qty(s, "s", sig)
    if a < 6000.0:
        return qty(s / 60.0, "min", sig)
    if a < 48 * 3600.0:
        return qty(s / 3600.0, "h", sig)
    return qty(s / 86400.0, "days", sig)


def hms(seconds, decimals: int = 0) -> str:
    """Hours, minutes and seconds: ``hms(5831.83, 1)`` is ``1 h 37 min 11.8 s``."""
    s = _finite(seconds, "seconds")
    if s < 0:
        raise ValueError(f"seconds: expected a length of time >= 0, got {s!r}")
    sec = round(s, decimals)
    h, rest = divmod(sec, 3600.0)
    m, sec = divmod(rest, 60.0)
    parts = []
    if h:
        parts.append(f"{int(h)} h")
    if h or m:
        parts.append(f"{int(m)} min")
    parts.append(f"{fixed(sec, decimals)} s")
    return " ".join(parts)


def _datetime64(t, name: str) -> np.datetime64:
    import pandas as pd

    try:
        ts = pd.Timestamp(t)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a UTC time, got {t!r}") from None
    if ts is pd.NaT:
        raise ValueError(f"{name}: a page cannot show NaT; give a time")
    if ts.tzinfo is not None:
        ts = ts.tz_convert("UTC").tz_localize(None)
    return np.datetime64(ts.value, "ns")


def utc(t, precision: str = "s") -> str:
    """A UTC time as a page shows it: ``2021-01-31 01:24:21 UTC`` (``precision`` ``"s"``),
    ``2021-01-31 01:24 UTC`` (``"m"``); never nanoseconds."""
    if precision not in ("s", "m"):
        raise ValueError(f"precision: expected 's' or 'm', got {precision!r}")
    v = _datetime64(t, "t")
    one = np.timedelta64(1, "s") if precision == "s" else np.timedelta64(1, "m")
    half = one.astype("timedelta64[ns]") // 2
    rounded = (v + half).astype(f"datetime64[{precision}]")   # round, not truncate
    return str(rounded).replace("T", " ") + " UTC"


def date(t) -> str:
    """The UTC date of a time: ``2021-01-31``."""
    return str(_datetime64(t, "t").astype("datetime64[D]"))


def number_word(n) -> str:
    """A whole number as the book writes it: words from zero to twelve, digits above."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise ValueError(f"n: expected a whole number, got {n!r}")
    n = int(n)
    if 0 <= n < len(_WORDS):
        return _WORDS[n]
    return _minus(_group(str(n)))


def count(n, singular: str, plural: str | None = None) -> str:
    """``count(7, "entry", "entries")`` is ``seven entries``; ``count(1, "orbit")`` is
    ``one orbit``."""
    word = number_word(n)
    return f"{word} {singular if int(n) == 1 else (plural or singular + 's')}"


def times(n) -> str:
    """``once``, ``twice``, ``three times``, ``14 times``."""
    k = int(n) if isinstance(n, (int, np.integer)) and not isinstance(n, bool) else None
    if k is None or k < 0:
        raise ValueError(f"n: expected a whole number >= 0, got {n!r}")
    return {1: "once", 2: "twice"}.get(k, f"{number_word(k)} times")


def join(items: Iterable[str], conjunction: str = "and") -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    items = [str(i) for i in items]
    if not items:
        raise ValueError("items: expected at least one item")
    if len(items) == 1:
        return items[0]
    return ", ".join(items[:-1]) + f" {conjunction} " + items[-1]


def orders_of_magnitude(ratio) -> int:
    """Whole decades between two values whose ratio is ``ratio`` (> 0): 0 for a ratio
    between 0.1 and 10 (exclusive), 1 up to 100 and from 0.01, and so on.  A ratio of
    0.17 is not an order of magnitude; 0.1 is."""
    r = _finite(ratio, "ratio")
    if r <= 0:
        raise ValueError(f"ratio: expected a positive ratio, got {r!r}")
    d = abs(math.log10(r))
    return int(math.floor(d + 1e-12))


def factor(ratio, sig: int = 2) -> str:
    """How a value compares with another, in words that fit their ratio, so that a
    sentence reads "A is {factor(A / B)} B":

    - within 10 % of 1: ``about the same as``;
    - above 1: ``1.5 times``, ``86 times``, ``about 2,300 times``;
    - below 1, near one over a whole number from 2 to 10 (within 7 %): ``about a sixth of``;
    - below 1 otherwise, down to 0.01: ``41 % of``, ``5.0 % of``;
    - below 0.01: ``1/300 of``.

    Whether the ratio is an order of magnitude is :func:`orders_of_magnitude`'s answer.
    """
    r = _finite(ratio, "ratio")
    if r <= 0:
        raise ValueError(f"ratio: expected a positive ratio, got {r!r}")
    if abs(math.log(r)) < math.log(1.1):
        return "about the same as"
    if r > 1:
        text = num(r, sig)
        return (f"about {text} times" if r >= 100 else f"{text} times")
    inv = 1.0 / r
    k = round(inv)
    if 2 <= k <= 10 and abs(inv / k - 1.0) < 0.07:
        return f"about {_FRACTIONS[k]} of"
    if r >= 0.01:
        return f"{pct(r, sig)} of"
    return f"1/{num(inv, sig)} of"


def claim(holds, statement: str, evidence: str = "") -> str:
    """A sentence with fixed wording, checked where the book builds: returns
    ``statement`` when ``holds`` is true, else raises :class:`ClaimError` naming the
    sentence and the ``evidence`` (the numbers that contradict it), so the build fails
    instead of printing a false sentence."""
    if not isinstance(statement, str) or not statement.strip():
        raise ValueError("statement: expected the sentence the book prints")
    if isinstance(holds, np.ndarray):
        if holds.size != 1:
            raise ValueError("holds: expected one truth value, got an array of "
                             f"{holds.size}; use .all() or .any()")
        holds = holds.item()
    if not holds:
        raise ClaimError(f"the book says {statement!r}, which is false for this TLE"
                         + (f": {evidence}" if evidence else ""))
    return statement


def check_text(text: str, name: str = "text") -> str:
    """``text`` if it holds none of the words a page must not show (``nan``, ``NaN``,
    ``NaT``, ``None``, ``inf``), else ``ValueError`` naming ``name``."""
    if not isinstance(text, str):
        raise ValueError(f"{name}: expected a string, got {type(text).__name__}")
    m = _BAD_TEXT.search(text)
    if m:
        raise ValueError(f"{name}: the text shows {m.group(0)!r}: {text!r}")
    return text


def glue(**texts: str) -> None:
    """Hand each formatted text to the page under its name (myst-nb ``glue``; a Markdown
    cell shows it with ``{glue:text}`name```).  Returns nothing, so a cell that ends with
    it shows nothing.

    Only strings are glued, so the page shows exactly the text that was formatted here;
    each is checked with :func:`check_text` before any is glued.
    """
    for key, text in texts.items():
        check_text(text, key)
    from myst_nb import glue as _glue  # the book's dependency, not the package's

    for key, text in texts.items():
        _glue(key, text, display=False)


def satellite(tle) -> str:
    """The satellite's name for a sentence: the element set's name without a trailing note
    in parentheses (``NAVSTAR 43 (USA 132)`` reads ``NAVSTAR 43``), or ``NORAD 44883`` when
    the set has no name."""
    name = re.sub(r"\s*\([^()]*\)\s*$", "", (getattr(tle, "name", "") or "").strip()).strip()
    return name or f"NORAD {tle.norad_id}"


def sgp4_stop(limit, after_epoch: bool = False) -> str:
    """The words for a span that :func:`cbers_srp.facts.propagation_limit` cut short, to
    follow the span's length: ``", ending a day before SGP4 stops on 2020-10-01 (error 6:
    mrt is less than 1.0 ...)"`` (with ``after_epoch``, also how long after the epoch SGP4
    stops); ``""`` when SGP4 reached the whole span."""
    f = limit["failure"]
    if f is None:
        return ""
    margin_s = (f["days"] - limit["days"]) * 86400.0
    before = "a day" if abs(margin_s - 86400.0) < 1.0 else duration(margin_s)
    after = f", {duration(f['days'] * 86400.0)} after the epoch" if after_epoch else ""
    return (f", ending {before} before SGP4 stops on {date(f['t_utc'])}{after} "
            f"(error {f['code']}: {f['reason']})")


def noise_free(x, scale, rel: float = 1e-9):
    """``x`` with every value whose size is at most ``rel`` times ``scale`` set to 0.0: a
    value of a computed quantity under its numerical noise (a sum of terms of size
    ``scale`` that cancel to rounding: the facet model's y torque, -8e-24 N m against
    1e-5 N m; an entry of a rotation matrix against 1; an angle against a turn) is shown
    as zero (or "none"), not as data.  ``scale`` (> 0, the quantity's own size, in the unit
    of ``x``) and ``x`` (a number or an array) must be finite, ``rel`` in (0, 1); returns a
    float or a float array of the shape of ``x``."""
    s = _finite(scale, "scale")
    if s <= 0.0:
        raise ValueError(f"scale: expected a positive size, got {s!r}")
    r = _finite(rel, "rel")
    if not 0.0 < r < 1.0:
        raise ValueError(f"rel: expected a fraction in (0, 1), got {r!r}")
    a = finite_array(x, "x")
    out = np.where(np.abs(a) <= r * s, 0.0, a)
    return float(out) if out.ndim == 0 else out


def significant(x, scale, rel: float = 1e-9) -> float:
    """The number ``x`` if it stands out of its quantity's numerical noise, else ``0.0``:
    :func:`noise_free` for one value (a ``ValueError`` for a non-finite ``x``)."""
    return float(noise_free(_finite(x, "x"), scale, rel))
