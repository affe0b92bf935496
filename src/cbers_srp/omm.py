"""Reading CCSDS Orbit Mean-Elements Messages (OMM): JSON, CSV, XML and KVN, as CelesTrak has them.

An OMM (CCSDS 502.0-B-3, "Orbit Data Messages", Sec. 4) carries the same SGP4 mean elements as a
TLE, by keyword instead of column, with room for 9-digit catalogue numbers.  CelesTrak's GP
data (celestrak.org/NORAD/documentation/gp-data-formats.php) come in four encodings:

``OMM JSON``  a list of objects (one per satellite), numbers as numbers or strings;
``OMM CSV``   a header row of keywords, one row per satellite (read with ``sgp4.omm.parse_csv``);
``OMM XML``   ``<ndm><omm><body><segment>`` with ``<metadata>`` and ``<data>`` (``<meanElements>``,
              ``<tleParameters>``), as ``sgp4.omm.parse_xml`` reads it, XML namespaces allowed;
``OMM KVN``   ``KEYWORD = value [unit]`` lines, a message starting at each ``CCSDS_OMM_VERS``.

The keywords read: ``OBJECT_NAME``, ``OBJECT_ID``, ``EPOCH``, ``MEAN_MOTION`` (rev/day),
``ECCENTRICITY``, ``INCLINATION``, ``RA_OF_ASC_NODE``, ``ARG_OF_PERICENTER``, ``MEAN_ANOMALY``
(deg), ``EPHEMERIS_TYPE``, ``CLASSIFICATION_TYPE``, ``NORAD_CAT_ID``, ``ELEMENT_SET_NO``,
``REV_AT_EPOCH``, ``BSTAR`` (1/earth radii), ``MEAN_MOTION_DOT`` (rev/day^2, the TLE's ndot/2),
``MEAN_MOTION_DDOT`` (rev/day^3, the TLE's nddot/6).  ``OBJECT_NAME``, ``OBJECT_ID``,
``CLASSIFICATION_TYPE`` (U), ``EPHEMERIS_TYPE`` (0), ``ELEMENT_SET_NO`` (999) and
``REV_AT_EPOCH`` (0) may be missing; every other one is required.  Where they are given,
``CENTER_NAME`` must be EARTH, ``REF_FRAME`` TEME, ``TIME_SYSTEM`` UTC and
``MEAN_ELEMENT_THEORY`` SGP4, since these are SGP4's elements.

A bad record is a :class:`TleError` naming the file, the record, its line where known, the
field, what was found and what was expected.
"""

from __future__ import annotations

import csv
import datetime as _dt
import io
import json
import math
import re
import xml.etree.ElementTree as ET

from ._validate import decimal_text, whole_text
from .timeutil import iso_match
from .element_errors import TleError
from .elements import NORAD_ID_MAX, ElementSet

__all__ = ["OMM_FORMATS", "detect_format", "parse_omm_text", "REQUIRED", "OPTIONAL"]

OMM_FORMATS = ("OMM JSON", "OMM CSV", "OMM XML", "OMM KVN")

REQUIRED = ("EPOCH", "MEAN_MOTION", "ECCENTRICITY", "INCLINATION", "RA_OF_ASC_NODE",
            "ARG_OF_PERICENTER", "MEAN_ANOMALY", "NORAD_CAT_ID", "BSTAR", "MEAN_MOTION_DOT",
            "MEAN_MOTION_DDOT")
"""The keywords every OMM record must give (SGP4 needs each of them)."""

OPTIONAL = {"OBJECT_NAME": "", "OBJECT_ID": "", "CLASSIFICATION_TYPE": "U",
            "EPHEMERIS_TYPE": 0, "ELEMENT_SET_NO": 999, "REV_AT_EPOCH": 0}
"""The keywords that may be missing, with the value taken then."""

_METADATA = {"CENTER_NAME": ("EARTH",), "REF_FRAME": ("TEME",), "TIME_SYSTEM": ("UTC",),
             "MEAN_ELEMENT_THEORY": ("SGP4", "SGP/SGP4")}
_KVN_LINE = re.compile(r"([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*?)\s*(\[[^\]]*\])?\s*")
# The day-of-year form CCSDS allows besides the calendar date (timeutil.iso_match's).
_EPOCH_DOY_RE = re.compile(r"(\d{4})-(\d{3})T(\d{2}):(\d{2}):(\d{2})(?:\.(\d+))?Z?", re.ASCII)
_LINE_END = re.compile(r"\r\n|\r|\n")
_WANT_EPOCH = "ISO 8601 UTC, e.g. '2021-01-31T06:30:00.123456' (or '2021-031T06:30:00')"


def detect_format(text: str) -> str:
    """'TLE', 'OMM JSON', 'OMM CSV', 'OMM XML' or 'OMM KVN', from the text (not a file name).

    A text whose second and third lines (the first non-blank ones) are a TLE's line 1 and
    line 2 is a TLE, whatever its first line holds: that is the name line, which may be any
    UTF-8 text (``<b>SAT``, ``[1] SAT``, ``{SAT}``, ``CCSDS_OMM_VERS = 2.0``, a CSV header)."""
    if _name_then_tle_lines(text):
        return "TLE"
    s = text.lstrip()
    if s.startswith(("[", "{")):
        return "OMM JSON"
    if s.startswith("<"):
        return "OMM XML"
    first = next((ln.strip() for ln in s.splitlines()
                  if ln.strip() and not ln.lstrip().startswith("COMMENT")), "")
    if re.match(r"CCSDS_OMM_VERS\s*=", first) or (
            re.match(r"[A-Z][A-Z0-9_]*\s*=", first) and "MEAN_MOTION" in text):
        return "OMM KVN"
    if "," in first and ("NORAD_CAT_ID" in first.upper() or "MEAN_MOTION" in first.upper()):
        return "OMM CSV"
    return "TLE"


def _name_then_tle_lines(text: str) -> bool:
    lines = []
    for ln in _LINE_END.split(text, maxsplit=64):  # blank lines first, then 3 lines
        if ln.strip():
            lines.append(ln)
            if len(lines) == 3:
                break
    return (len(lines) == 3 and lines[1].startswith("1 ") and lines[2].startswith("2 ")
            and not lines[0].startswith(("1 ", "2 ")))


# --------------------------------------------------------------------------- records


class _Record:
    """One message's keywords: ``values[KEY] = (value, line number or None)``."""

    def __init__(self, number: int, first_line=None):
        self.number = number
        self.values: dict = {}
        self.lines = None if first_line is None else [first_line, first_line]

    def add(self, key, value, line=None):
        self.values[key] = (value, line)
        if line is not None and self.lines is not None:
            self.lines[1] = line


def _json_records(text, path):
    def no_constant(name):
        raise ValueError(f"{name} is not a number JSON allows")

    try:
        data = json.loads(text, parse_constant=no_constant)
    except RecursionError:
        raise TleError("not valid JSON (nested too deeply)", path=path, text_kind="OMM text",
                       expected="a JSON list of OMM objects, as CelesTrak's FORMAT=json") from None
    except (json.JSONDecodeError, ValueError) as exc:
        line = getattr(exc, "lineno", None)
        raise TleError(f"not valid JSON ({getattr(exc, 'msg', exc)})", path=path,
                       line_number=line, text_kind="OMM text",
                       found=(f"column {exc.colno}" if hasattr(exc, "colno") else None),
                       expected="a JSON list of OMM objects, as CelesTrak's FORMAT=json") from None
    items = data if isinstance(data, list) else [data]
    if not items:
        raise TleError("empty JSON list: no OMM records", path=path, text_kind="OMM text",
                       expected="a JSON list of OMM objects, as CelesTrak's FORMAT=json")
    records = []
    for k, item in enumerate(items, start=1):
        rec = _Record(k)
        if not isinstance(item, dict):
            rec.add("__error__", f"a JSON {type(item).__name__}, not an object")
        else:
            for key, value in item.items():
                rec.add(str(key).strip().upper(), value)
        records.append(rec)
    return records


def _csv_records(text, path):
    from sgp4 import omm as sgp4_omm

    reader = sgp4_omm.parse_csv(io.StringIO(text, newline=""))
    try:
        header = [h.strip().upper() for h in (reader.fieldnames or [])]
    except csv.Error as exc:
        raise TleError(f"not valid CSV ({exc})", path=path, line_number=1,
                       text_kind="OMM text") from None
    reader.fieldnames = header
    records, line = [], reader.line_num
    try:
        for k, row in enumerate(reader, start=1):
            rec = _Record(k, line + 1)
            line = reader.line_num
            rec.lines[1] = line
            for key, value in row.items():
                if key is None:  # more values than the header has keywords
                    rec.add("__error__", f"{len(header) + len(value)} values for the "
                                         f"{len(header)} keywords of the header", line)
                elif key:
                    rec.add(key, value, line)
            records.append(rec)
    except csv.Error as exc:
        raise TleError(f"not valid CSV ({exc})", path=path, line_number=reader.line_num,
                       text_kind="OMM text") from None
    if not records:  # a download cut after its header line
        raise TleError("a CSV header and no records: no OMM data", path=path, line_number=1,
                       text_kind="OMM text",
                       expected="one OMM record per line after the header, as CelesTrak's "
                                "FORMAT=csv")
    return records


def _local(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _xml_records(text, path):
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        line, col = getattr(exc, "position", (None, None))
        raise TleError(f"not valid XML ({exc})", path=path, line_number=line,
                       found=None if col is None else f"column {col + 1}", text_kind="OMM text",
                       expected="an OMM in XML, as CelesTrak's FORMAT=xml") from None
    segments = [el for el in root.iter() if _local(el.tag) == "segment"]
    if not segments:
        raise TleError("no <segment> in the XML: not an OMM", path=path, text_kind="OMM text",
                       expected="<ndm><omm><body><segment> ... as CelesTrak's FORMAT=xml")
    records = []
    for k, seg in enumerate(segments, start=1):
        rec = _Record(k)
        for block in seg.iter():
            if _local(block.tag) in ("metadata", "meanElements", "tleParameters"):
                for field in block:
                    rec.add(_local(field.tag).strip().upper(), (field.text or "").strip())
        records.append(rec)
    return records


def _kvn_records(text, path):
    records, rec = [], None
    for i, raw in enumerate(_LINE_END.split(text), start=1):
        line = raw.strip()
        if not line or line.startswith("COMMENT"):
            continue
        m = _KVN_LINE.fullmatch(line)
        if m is None:
            raise TleError("not a 'KEYWORD = value' line", path=path, line_number=i,
                           found=repr(line[:40]), text_kind="OMM text",
                           expected="KVN lines such as 'MEAN_MOTION = 14.81524922'")
        key, value = m.group(1).upper(), m.group(2)
        if rec is None or key == "CCSDS_OMM_VERS":
            rec = _Record(len(records) + 1, i)
            records.append(rec)
        if key in rec.values and key != "CCSDS_OMM_VERS":
            first = rec.values[key][1]
            rec.add("__error__", f"keyword {key} given twice (lines {first} and {i})", i)
        rec.add(key, value, i)
    return records


_READERS = {"OMM JSON": _json_records, "OMM CSV": _csv_records, "OMM XML": _xml_records,
            "OMM KVN": _kvn_records}


# --------------------------------------------------------------------------- fields


def _number(value, integer=False):
    """A JSON number or a numeric string (ASCII decimals, _validate) as float (or int);
    ValueError for anything else."""
    if isinstance(value, str):
        if integer:
            return whole_text(value, 10 ** 18)  # past every field's bound (_int checks)
        x = decimal_text(value)
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(value)
    elif integer:
        if not isinstance(value, int):  # 25544.0 is not a catalogue number
            raise ValueError(value)
        return value
    else:
        x = float(value)
    if not math.isfinite(x):
        raise ValueError(value)
    return x


def _get(rec, key):
    value, line = rec.values.get(key, (None, None))
    blank = value is None or (isinstance(value, str) and not value.strip())
    return (None if blank else value), line


def _real(rec, key, expected, lo=None, hi=None, hi_in=True):
    value, line = _get(rec, key)
    if value is None:
        raise _Bad(key, line, "missing" if key not in rec.values else "blank", None, expected)
    try:
        x = _number(value)
    except ValueError:
        raise _Bad(key, line, "not a number", repr(value), expected) from None
    if (lo is not None and x < lo) or (hi is not None and (x > hi if hi_in else x >= hi)):
        raise _Bad(key, line, f"{x:g} is out of range", repr(value), expected)
    return x


def _int(rec, key, expected, hi):
    value, line = _get(rec, key)
    if value is None:
        if key in OPTIONAL:
            return OPTIONAL[key]
        raise _Bad(key, line, "missing" if key not in rec.values else "blank", None, expected)
    try:
        x = _number(value, integer=True)
    except ValueError:
        raise _Bad(key, line, "not a whole number", repr(value), expected) from None
    if not 0 <= x <= hi:
        raise _Bad(key, line, f"{x} is out of range", repr(value), expected)
    return x


def _epoch(rec):
    value, line = _get(rec, "EPOCH")
    if value is None:
        raise _Bad("EPOCH", line, "missing" if "EPOCH" not in rec.values else "blank", None,
                   _WANT_EPOCH)
    s = str(value).strip()
    m, doy = iso_match(s), _EPOCH_DOY_RE.fullmatch(s)
    # The OMM form of it: a four-digit year, a whole time of day to the second, UTC (no offset).
    if m and (m["ss"] is None or (m["zone"] or "Z").upper() != "Z" or len(m["year"]) != 4):
        m = None
    try:
        if m:
            y, mo, d, hh, mm, ss = (m[k] for k in ("year", "month", "day", "hh", "mm", "ss"))
            frac = (m["frac"] or ".")[1:] or None
            base = _dt.datetime(int(y), int(mo), int(d), tzinfo=_dt.UTC)
        elif doy:
            y, dd, hh, mm, ss, frac = doy.groups()
            base = (_dt.datetime(int(y), 1, 1, tzinfo=_dt.UTC)
                    + _dt.timedelta(days=int(dd) - 1))
            if base.year != int(y) or int(dd) < 1:
                raise ValueError
        else:
            raise ValueError
        if int(hh) > 23 or int(mm) > 59 or int(ss) > 59:
            raise ValueError
    except ValueError:
        why = "a leap second (:60) cannot be an SGP4 epoch" if re.search(r":60(\.|Z|$)", s) \
            else "not a date and time"
        raise _Bad("EPOCH", line, why, repr(value), _WANT_EPOCH) from None
    digits = frac or "0"
    # Microseconds, rounded half up exactly from the decimal digits.
    micro = (int(digits) * 10 ** 6 * 2 + 10 ** len(digits)) // (2 * 10 ** len(digits))
    return base + _dt.timedelta(hours=int(hh), minutes=int(mm), seconds=int(ss),
                                microseconds=micro)


class _Bad(Exception):
    def __init__(self, field, line, reason, found, expected):
        super().__init__(reason)
        self.field, self.line, self.reason, self.found, self.expected = \
            field, line, reason, found, expected


def _check_metadata(rec):
    if "__error__" in rec.values:
        value, line = rec.values["__error__"]
        raise _Bad(None, line, value, None, "one OMM object per record")
    for key, allowed in _METADATA.items():
        value, line = _get(rec, key)
        if value is not None and str(value).strip().upper() not in allowed:
            raise _Bad(key, line, "these are not SGP4 elements of an Earth satellite in TEME/UTC",
                       repr(value), " or ".join(allowed))


def _text(rec, key) -> str:
    value, _ = _get(rec, key)
    return str(OPTIONAL[key]) if value is None else str(value).strip()


def _designator(rec) -> str:
    value, line = _get(rec, "OBJECT_ID")
    s = "" if value is None else str(value).strip().upper()
    if s in ("", "UNKNOWN"):
        return ""
    m = re.fullmatch(r"(\d{2})(\d{2})-(\d{3})([A-Z]{1,3})", s)
    if m is None:
        raise _Bad("OBJECT_ID", line, "not an international designator", repr(value),
                   "YYYY-NNNP, e.g. '2019-093E'")
    return m.group(2) + m.group(3) + m.group(4)


def _record_elements(rec, fmt) -> ElementSet:
    _check_metadata(rec)
    deg360 = "degrees in [0, 360]"
    kw = dict(
        name=_text(rec, "OBJECT_NAME"),
        norad_id=_int(rec, "NORAD_CAT_ID", f"a catalogue number 0-{NORAD_ID_MAX:,}",
                      NORAD_ID_MAX),
        intl_designator=_designator(rec),
        epoch=_epoch(rec),
        mean_motion_rev_day=_real(rec, "MEAN_MOTION", "rev/day > 0, e.g. 14.81524922", lo=0.0),
        eccentricity=_real(rec, "ECCENTRICITY", "0 <= e < 1", 0.0, 1.0, hi_in=False),
        inclination_deg=_real(rec, "INCLINATION", "degrees in [0, 180]", 0.0, 180.0),
        raan_deg=_real(rec, "RA_OF_ASC_NODE", deg360, 0.0, 360.0),
        arg_perigee_deg=_real(rec, "ARG_OF_PERICENTER", deg360, 0.0, 360.0),
        mean_anomaly_deg=_real(rec, "MEAN_ANOMALY", deg360, 0.0, 360.0),
        bstar=_real(rec, "BSTAR", "B* in 1/earth radii, e.g. 0.00011727"),
        ndot_over_2_rev_day2=_real(rec, "MEAN_MOTION_DOT", "rev/day^2, e.g. 7.2e-07"),
        nddot_over_6_rev_day3=_real(rec, "MEAN_MOTION_DDOT", "rev/day^3, e.g. 0"),
        classification=_text(rec, "CLASSIFICATION_TYPE").upper() or "U",
        ephemeris_type=_int(rec, "EPHEMERIS_TYPE", "a digit 0-9 (0: SGP4)", 9),
        element_set_number=_int(rec, "ELEMENT_SET_NO", "a whole number >= 0", 10 ** 9),
        rev_number=_int(rec, "REV_AT_EPOCH", "a whole number >= 0", 10 ** 12),
    )
    if kw["mean_motion_rev_day"] == 0.0:
        value, line = _get(rec, "MEAN_MOTION")
        raise _Bad("MEAN_MOTION", line, "mean motion 0 rev/day is not positive", repr(value),
                   "rev/day > 0")
    try:
        return ElementSet(source_format=fmt, **kw)
    except ValueError as exc:  # a field that the checks above let through
        raise _Bad(None, None, str(exc), None, None) from None


def parse_omm_text(text: str, fmt: str, path, on_error: str):
    """The element sets of an OMM text in format ``fmt`` (see :func:`detect_format`):
    ``(element sets, TleErrors of the records skipped)``."""
    bad = re.search("[\udc80-\udcff]", text)  # bytes kept by surrogateescape: not UTF-8
    if bad:
        i = bad.start()
        raise TleError("non-ASCII byte (not UTF-8 text)", path=path, text_kind="OMM text",
                       line_number=len(_LINE_END.split(text[:i])),
                       found=f"byte 0x{ord(text[i]) - 0xDC00:02X}", expected="UTF-8 text")
    records = _READERS[fmt](text, path)
    sets, errors = [], []
    n = len(records)
    for rec in records:
        try:
            sets.append(_record_elements(rec, fmt))
        except _Bad as why:
            err = TleError(why.reason, path=path, set_number=rec.number,
                           set_lines=None if rec.lines is None else tuple(rec.lines),
                           n_sets=n, unit="record", line_number=why.line, field=why.field,
                           found=why.found,
                           expected=why.expected, text_kind="OMM text")
            if on_error == "raise":
                raise err from None
            err.set_name = _text(rec, "OBJECT_NAME") or None
            try:
                err.set_norad = _number(_get(rec, "NORAD_CAT_ID")[0], integer=True)
            except (ValueError, TypeError):
                err.set_norad = None
            errors.append(err)
    return sets, errors
