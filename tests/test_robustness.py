"""Robustness (issue 6): every bad input gets a clear error at the edge, naming what is wrong.

* TLE files: each case the issue lists, read from a file, gives a ``TleError`` naming the file,
  the line, the columns and what was expected.  ``tests/test_tle.py`` checks the wording of
  each reason (its ``ERROR_CASES``); here the same cases and the ones it lacks are checked
  for the four parts of the contract, and the cases where a part is missing are named.
* Propagation: far times warn with the distance, SGP4 errors name the first bad time and
  SGP4's reason, bad times are refused, and no time gives a silent NaN or a wrapped date.
* Numbers: ``solve_kepler``, the frames and the SRP functions refuse NaN, infinities and
  out-of-range values with a ``ValueError`` that names the argument.
* A scalar and a length-1 array give the same numbers, for every public vectorised function.

A gap found here (the library does not do what the issue asks yet) is marked with
``gap(reason)``, a strict xfail saying what happens instead; when the library is fixed the
test passes, strict xfail turns that into a failure, and the marker must go.  The 24 gaps
of the first version of this file are fixed; none is open.
"""

from __future__ import annotations

import datetime as dt
import math
import os
import pickle
import warnings

import numpy as np
import pytest

from cbers_srp import (environment, facts, frames, geometry, groundtrack, kepler, orbit, seasons,
                       shadow, spacecraft, srp, sun)
from cbers_srp import tle as T
from cbers_srp.constants import AU_KM, EARTH_RADIUS_KM, MU_EARTH_KM3_S2
from cbers_srp.orbit import KeplerOrbit, PropagationError, PropagationRangeWarning
from cbers_srp.tle import TleError, format_tle, read_tles

import test_tle as TT  # the published ISS 2008 set and the error table

UTC = dt.UTC
ISS_NAME, L1, L2 = TT.ISS_L
NOAA_NAME, N1, N2 = TT.NOAA14.splitlines()


def gap(reason):
    return pytest.mark.xfail(strict=True, reason=f"gap (issue 6): {reason}")


# --------------------------------------------------------------------------- TLE files

# The issue's list, in its words: (file bytes, line number of the error, columns or None).
ISSUE_CASES = {
    "wrong checksum": (TT._with(l1=L1[:68] + "8"), 2, (69, 69)),
    "short line": (TT._with(l2=L2[:60]), 3, (61, 69)),
    "long line": (TT._with(l2=L2 + "12"), 3, (70, 71)),
    "tab": (TT._with(l2=L2[:7] + "\t" + L2[8:]), 3, (8, 8)),
    "non-ASCII character": (TT._with(l1=L1[:9] + "\u00d8" + L1[10:]), 2, (10, 10)),
    "missing line 1": (f"{ISS_NAME}\n{L2}\n", 2, (1, 1)),
    "line 2 before line 1": (f"{ISS_NAME}\n{L2}\n{L1}\n", 2, (1, 1)),
    "two lines of different satellites": (f"{ISS_NAME}\n{L1}\n{N2}\n", 3, (3, 7)),
    "different satellites, no name": (f"{N1}\n{L2}\n", 2, (3, 7)),
    "eccentricity of 1 or more": (TT._with(l2=TT._sub(L2, 27, 33, "1.50000")), 3, (27, 33)),
    "negative mean motion": (TT._with(l2=TT._sub(L2, 53, 63, "-0.00000001")), 3, (53, 63)),
    "epoch day 0": (TT._with(l1=TT._sub(L1, 19, 32, "21000.00000000")), 2, (21, 32)),
    "epoch day 367": (TT._with(l1=TT._sub(L1, 19, 32, "20367.00000000")), 2, (21, 32)),
    "CRLF file keeps line numbers": (TT._with(l1=L1[:68] + "0").replace("\n", "\r\n"), 2, (69, 69)),
}


def _read_file(tmp_path, content, name="user file.tle"):
    f = tmp_path / name
    f.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
    with pytest.raises(TleError) as info:
        read_tles(f)
    return f, info.value


@pytest.mark.parametrize("case", ISSUE_CASES, ids=str)
def test_issue_tle_case_names_file_line_columns_and_expected(case, tmp_path):
    content, line, cols = ISSUE_CASES[case]
    f, err = _read_file(tmp_path, content)
    msg = str(err)
    assert err.path == str(f) and msg.startswith(f"{f}, ")
    assert err.line_number == line and f"line {line}" in msg
    assert err.columns == cols
    c0, c1 = cols
    assert (f"column {c0}" if c0 == c1 else f"columns {c0}-{c1}") in msg
    assert err.expected and f"; expected {err.expected}" in msg
    assert err.found and f"; found {err.found}" in msg
    # on_error="skip" reports the same error and keeps nothing of the broken set.
    with pytest.warns(T.TleSkipWarning, match="expected"):
        kept = read_tles(f, on_error="skip")
    assert str(kept.errors[0]) == msg
    assert all(t.norad_id not in (25544, 23455) or t.line1 in content for t in kept)


@pytest.mark.parametrize("case", TT.ERROR_CASES, ids=str)
def test_every_error_of_test_tle_says_what_was_expected_and_found(case, tmp_path):
    text, line, _ = TT.ERROR_CASES[case]
    f, err = _read_file(tmp_path, text)
    assert err.expected and str(err).endswith(f"; expected {err.expected}")
    assert err.found is not None and f"; found {err.found}" in str(err)
    assert err.line_number == line and err.reason


# Whole-file problems: line number where there is one, what was expected; they raise in
# both modes (tests/test_tle.py::test_file_level_errors checks the reasons).
@pytest.mark.parametrize("content,line", [
    (b"", None),
    (b"\r\n \n\t\n", None),  # spaces and tabs only: blank lines, an empty file
    (b"ISS (ZARYA)\nNOAA 14\n", 1),
    (b"\x7fELF\x02\x01\x01\x00\x00\x00", 1),
    (b"\x1f\x8b\x08\x00" + bytes(range(256)), None),  # gzip data that cannot be unpacked
])
def test_file_level_errors_name_the_file_and_what_was_expected(content, line, tmp_path):
    f, err = _read_file(tmp_path, content)
    assert err.path == str(f) and str(err).startswith(str(f))
    assert err.line_number == line
    assert err.expected
    with pytest.raises(TleError) as again:
        read_tles(f, on_error="skip")
    assert str(again.value) == str(err)


@pytest.mark.parametrize("content,line,cols", [
    pytest.param(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", 3, (1, 1), id="binary: NUL column"),
    pytest.param(b"ISS (ZARYA)\nNOAA 14\n", 1, (1, 2), id="name lines only: columns 1-2"),
    pytest.param(f"{ISS_NAME}\n{L1}\n{NOAA_NAME}\n{N1}\n{N2}\n".encode(), 3, (1, 2),
                 id="missing line 2 before another set: columns 1-2 of the line found"),
])
def test_file_level_errors_give_columns_too(content, line, cols, tmp_path):
    f, err = _read_file(tmp_path, content)
    assert err.line_number == line and err.columns == cols


def test_missing_or_unreadable_file(tmp_path):
    missing = tmp_path / "no such.tle"
    with pytest.raises(TleError) as info:
        read_tles(missing)
    assert isinstance(info.value, FileNotFoundError) and str(missing) in str(info.value)
    assert pickle.loads(pickle.dumps(info.value)).path == str(missing)
    if os.geteuid() != 0:  # root reads anything
        locked = tmp_path / "locked.tle"
        locked.write_text(TT.ISS_2008)
        locked.chmod(0)
        with pytest.raises(TleError, match="cannot read the file"):
            read_tles(locked)


def test_bad_set_first_middle_last_is_named_and_skip_keeps_the_rest(tmp_path):
    good = [TT.ISS_2008, TT.NOAA14, T.DEFAULT_TLE_PATH.read_text()]
    bad = TT._with(l2=TT._sub(L2, 53, 63, "-5.72125391"))
    for k in range(4):
        sets = good[:k] + [bad] + good[k:]
        f = tmp_path / f"bad{k}.tle"
        f.write_text("".join(sets))
        with pytest.raises(TleError) as info:
            read_tles(f)
        first = 3 * k + 1
        assert str(info.value).startswith(f"{f}, set {k + 1} (lines {first}-{first + 2}), "
                                          f"line {first + 2} (TLE line 2), columns 53-63")
        with pytest.warns(T.TleSkipWarning):
            kept = read_tles(f, on_error="skip")
        assert [t.line1 for t in kept] == [read_tles(s)[0].line1 for s in good]
        assert len(kept.errors) == 1 and kept.errors[0].set_number == k + 1
        assert kept.errors[0].path == str(f)


# --------------------------------------------------------------------------- propagation


@pytest.fixture(scope="module")
def tle():
    return T.load_tle()


def _decaying():
    # B* = -0.9 at 15 rev/day: SGP4 reports the decay (error 6) about four days in.
    return read_tles(format_tle("DECAY TEST", 99998, "", dt.datetime(2021, 1, 31, tzinfo=UTC),
                                51.6, 0.0, 0.001, 0.0, 0.0, 15.0, -0.9))[0]


def test_sgp4_decay_names_the_first_bad_time_and_sgp4s_reason():
    bad = _decaying()
    t64 = bad.epoch_datetime64 + np.arange(0, 10 * 86400, 3600).astype("timedelta64[s]")
    with pytest.raises(PropagationError) as info:
        orbit.sgp4_propagate(bad, t64)
    err = info.value
    assert err.code == 6 and "decayed" in err.reason
    i = err.index
    assert err.time == t64[i] and err.seconds_since_epoch == pytest.approx(3600.0 * i)
    msg = str(err)
    assert f"t[{i}] = {np.datetime_as_string(t64[i], unit='ms')} UTC" in msg
    assert "error 6" in msg and err.reason in msg and "DECAY TEST" in msg
    orbit.sgp4_propagate(bad, t64[:i])  # the times before it are fine
    back = pickle.loads(pickle.dumps(err))
    assert str(back) == msg and back.index == i and back.code == 6


@pytest.mark.parametrize("days", [30.5, -45.0, 400.0])
def test_far_times_warn_naming_the_distance(days, tle):
    orb = KeplerOrbit.from_tle(tle)
    t = np.sort(np.array([0.0, days * 86400.0]))
    for run in (lambda: orbit.sgp4_propagate(tle, t), lambda: orb.propagate(t),
                lambda: orb.anomalies(t)):
        with pytest.warns(PropagationRangeWarning, match=rf"{abs(days):.1f} days from the TLE epoch"):
            run()


@pytest.mark.parametrize("t,words", [
    (np.array([0.0, -np.inf]), r"t: element 1 is -inf"),
    (np.array([np.nan]), r"t: element 0 is nan"),
    (np.array([5.0, 4.0]), r"sorted.*element 1"),
    (np.array(["2021-02-01T00:00", "2021-01-31T23:00"], dtype="datetime64[m]"), r"sorted"),
    (np.array(["2021-02-01", "NaT"], dtype="datetime64[D]"), r"NaT"),
    (1j, r"complex"),
    (np.zeros((1, 1)), r"1-D"),
])
def test_bad_times_are_refused_by_every_propagator(t, words, tle):
    orb = KeplerOrbit.from_tle(tle)
    for run in (lambda: orbit.sgp4_propagate(tle, t), lambda: orb.propagate(t),
                lambda: orb.anomalies(t), lambda: srp.torque_history(tle, t)):
        with pytest.raises(ValueError, match=words):
            run()


def test_absurd_seconds_are_refused_not_nan(tle):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        with pytest.raises(ValueError, match="t: "):
            orbit.sgp4_propagate(tle, 1e300)


def test_torque_history_huge_seconds_message(tle):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        warnings.simplefilter("ignore", RuntimeWarning)  # numpy's 'invalid value in cast'
        with pytest.raises(ValueError) as info:
            srp.torque_history(tle, np.array([0.0, 1e12]))
    assert "NaT" not in str(info.value) and "t: " in str(info.value)


@pytest.mark.parametrize("when", ["3000-01-01", "1600-01-01"])
def test_dates_outside_datetime64_ns_are_refused_not_wrapped(when, tle):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        with pytest.raises(ValueError, match="t: "):
            orbit.sgp4_propagate(tle, np.datetime64(when, "D"))


@pytest.mark.parametrize("call", [lambda: orbit.sgp4_propagate("ISS", 0.0),
                                  lambda: KeplerOrbit.from_tle(None)],
                         ids=["sgp4_propagate", "KeplerOrbit.from_tle"])
def test_propagators_name_a_bad_tle_argument(call):
    with pytest.raises(ValueError, match="tle"):
        call()


def test_boolean_times_are_refused(tle):
    with pytest.raises(ValueError, match="t: "):
        orbit.sgp4_propagate(tle, np.array([False, True]))


# --------------------------------------------------------------------------- numbers

N_, S_ = [0.0, 0.0, 1.0], [0.0, 0.6, 0.8]
NUMBER_CASES = [
    # solve_kepler and the anomalies
    (lambda: kepler.solve_kepler(np.nan, 0.1), "mean_anomaly_rad"),
    (lambda: kepler.solve_kepler([0.0, np.inf], 0.1), "mean_anomaly_rad"),
    (lambda: kepler.solve_kepler(1.0, 1.0), "eccentricity"),
    (lambda: kepler.solve_kepler(1.0, -1e-300), "eccentricity"),
    (lambda: kepler.solve_kepler(1.0, [0.1, 1.5]), "eccentricity"),
    (lambda: kepler.solve_kepler(1.0, np.nan), "eccentricity"),
    (lambda: kepler.solve_kepler(1.0, 0.1, tol_rad=0.0), "tol_rad"),
    (lambda: kepler.solve_kepler(1.0, 0.1, tol_rad=np.nan), "tol_rad"),
    (lambda: kepler.eccentric_to_true(np.inf, 0.1), "E_rad"),
    (lambda: kepler.true_to_eccentric(0.1, 1.0), "e"),
    (lambda: kepler.eccentric_to_mean(0.1, -0.5), "e"),
    (lambda: kepler.mean_to_true(np.nan, 0.1), "mean_anomaly_rad"),
    (lambda: kepler.true_to_mean(0.1, np.inf), "e"),
    (lambda: kepler.newton_iterates(0.1, 0.1, n_steps=-1), "n_steps"),
    # frames
    (lambda: frames.R1(np.nan), "angle_rad"),
    (lambda: frames.R3([0.0, -np.inf]), "angle_rad"),
    (lambda: frames.orbital_to_eci(0.0, np.nan, 0.0), "inc_rad"),
    (lambda: frames.parallel_to_satellite(np.inf, 0.0), "alpha_rad"),
    (lambda: frames.satellite_to_principal(np.nan), "theta_rad"),
    (lambda: frames.orbital_to_satellite(0, 0, np.nan, 0, 0), "u_rad"),
    (lambda: frames.orbital_to_principal(0, 0, 0, 0, np.inf, 0), "delta_rad"),
    (lambda: frames.parallel_to_principal(0, 0, "x"), "theta_rad"),
    # SRP
    (lambda: srp.solar_pressure_Pa(np.nan), "sun_distance_km"),
    (lambda: srp.solar_pressure_Pa(-AU_KM), "sun_distance_km"),
    (lambda: srp.solar_pressure_Pa(AU_KM, np.inf), "solar_constant_W_m2"),
    (lambda: srp.solar_pressure_Pa(AU_KM, 0.0), "solar_constant_W_m2"),
    (lambda: srp.plate_force_N(N_, S_, -0.5, 0.1, 0.1, 4.5e-6), "area_m2"),
    (lambda: srp.plate_force_N(N_, S_, np.inf, 0.1, 0.1, 4.5e-6), "area_m2"),
    (lambda: srp.plate_force_N(N_, S_, 1.0, 0.7, 0.31, 4.5e-6), "specular"),
    (lambda: srp.plate_force_N(N_, S_, 1.0, [0.1, 0.5], [0.1, 0.6], 4.5e-6), "specular"),
    (lambda: srp.plate_force_N(N_, S_, 1.0, np.nan, 0.1, 4.5e-6), "specular"),
    (lambda: srp.plate_force_N(N_, S_, 1.0, 0.1, -1e-3, 4.5e-6), "diffuse"),
    (lambda: srp.plate_force_N(N_, S_, 1.0, 0.1, 0.1, np.nan), "pressure_Pa"),
    (lambda: srp.plate_force_N([np.inf, 0, 0], S_, 1.0, 0.1, 0.1, 4.5e-6), "normal"),
    (lambda: srp.plate_force_N(N_, [0, 0, 2.0], 1.0, 0.1, 0.1, 4.5e-6), "sun_dir"),
    (lambda: srp.plate_torque_Nm([0, 0, np.nan], [1, 0, 0]), "r_cp_m"),
    (lambda: srp.plate_torque_Nm([0, 0, 1], [np.inf, 0, 0]), "force_N"),
    (lambda: srp.fuming_kuga_torque_Nm(np.nan), "u_rad"),
    (lambda: srp.fuming_kuga_norm_Nm([0.0, np.inf]), "u_rad"),
    (lambda: srp.array_in_plane_force_N(1.0, 0.6, 0.6, 0.1, 4.5e-6), "specular"),
    (lambda: srp.array_in_plane_force_N(1.0, 0.1, 0.1, np.nan, 4.5e-6), "beta_rad"),
    (lambda: srp.georgevic_constant_N(np.nan), "solar_constant_W_m2"),
    (lambda: shadow.shadow_fraction([7000.0, 0, np.nan], [AU_KM, 0, 0]), "r_sat_km"),
    (lambda: shadow.shadow_fraction([7000.0, 0, 0], [np.inf, 0, 0]), "r_sun_km"),
    (lambda: groundtrack.ecef_to_geodetic("abc"), "r_ecef_km"),
    (lambda: groundtrack.geodetic_to_ecef(np.nan, 0.0), "lat_deg"),
]


@pytest.mark.parametrize("call,name", NUMBER_CASES,
                         ids=[f"{k:02d}-{n}" for k, (_, n) in enumerate(NUMBER_CASES)])
def test_numbers_are_refused_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        call()


# Found as gaps (issue 6), fixed: numpy's messages, NaN through rotate, out-of-range values.
MORE_NUMBER_CASES = [
    pytest.param(lambda: frames.rotate(np.eye(3), [np.nan, 0.0, 0.0]), "vectors",
                 id="rotate NaN vector gives NaN"),
    pytest.param(lambda: frames.rotate(np.full((3, 3), np.inf), [1.0, 0, 0]), "matrix",
                 id="rotate inf matrix gives NaN"),
    pytest.param(lambda: frames.rotate("R3", [1.0, 0, 0]), "matrix",
                 id="rotate string: numpy's 'could not convert string to float'"),
    pytest.param(lambda: frames.rotate(np.zeros((2, 3, 3)), np.zeros((4, 3))), "matrix",
                 id="rotate shapes: einsum's broadcast message"),
    pytest.param(lambda: kepler.solve_kepler(1.0, 0.1, tol_rad="fine"), "tol_rad",
                 id="solve_kepler tol_rad string: 'could not convert string to float'"),
    pytest.param(lambda: kepler.solve_kepler(np.zeros(3), np.zeros(4)), "mean_anomaly_rad",
                 id="solve_kepler shapes: numpy's 'shape mismatch' message"),
    pytest.param(lambda: srp.array_in_plane_force_N(-1.0, 0.1, 0.1, 0.1, 4.5e-6), "area_m2",
                 id="array_in_plane_force_N negative area accepted"),
    pytest.param(lambda: srp.array_in_plane_force_N(1.0, 0.1, 0.1, 0.1, -4.5e-6), "pressure_Pa",
                 id="array_in_plane_force_N negative pressure accepted"),
    pytest.param(lambda: srp.plate_force_report_eq_5_5_N(N_, N_, 1.0, 2.0, 2.0, 4.5e-6), "beta",
                 id="plate_force_report_eq_5_5_N beta, gamma outside [0, 1] accepted"),
    pytest.param(lambda: srp.plate_force_report_eq_5_5_N(N_, N_, -1.0, 0.5, 0.5, 4.5e-6),
                 "area_m2", id="plate_force_report_eq_5_5_N negative area accepted"),
    pytest.param(lambda: srp.first_harmonic([0.0, 1.0], [1.0, 2.0]), "u_rad",
                 id="first_harmonic with 2 samples fits 3 unknowns silently"),
    pytest.param(lambda: groundtrack.geodetic_to_ecef("north", 0.0), "lat_deg",
                 id="geodetic_to_ecef string: 'could not convert string to float'"),
]


@pytest.mark.parametrize("call,name", MORE_NUMBER_CASES)
def test_more_numbers_are_refused_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"^{name}\b"):
        call()


def test_empty_arrays_give_empty_results():
    """Nothing in, nothing out (no numpy reduction error), where the library allows it."""
    assert srp.solar_pressure_Pa(np.array([])).shape == (0,)
    assert kepler.solve_kepler(np.array([]), 0.1).shape == (0,)
    assert frames.orbital_to_eci(np.array([]), 0.0, 0.0).shape == (0, 3, 3)
    assert srp.fuming_kuga_torque_Nm(np.array([])).shape == (0, 3)
    assert srp.plate_force_N(np.zeros((0, 3)), N_, 1.0, 0.1, 0.1, 4.5e-6).shape == (0, 3)
    # (was numpy's 'zero-size array to reduction operation' from inside the shadow test)
    assert shadow.shadow_fraction(np.zeros((0, 3)), [AU_KM, 0, 0]).shape == (0,)
    assert shadow.shadow_fraction(np.zeros((2, 0, 3)), [AU_KM, 0, 0]).shape == (2, 0)


# --------------------------------------------------------------------------- scalar vs array

T0 = np.datetime64("2021-01-31T06:00:00", "ns")
R_SAT = [-6500.0, 1200.0, -2300.0]
V_SAT = [1.0, 7.2, -1.5]

# (name, function, scalar arguments, the index of the argument made a length-1 array)
SCALAR_CASES = [
    ("solve_kepler", kepler.solve_kepler, (2.5, 0.3), (0, 1)),
    ("eccentric_to_true", kepler.eccentric_to_true, (2.5, 0.3), (0, 1)),
    ("true_to_eccentric", kepler.true_to_eccentric, (2.5, 0.3), (0, 1)),
    ("eccentric_to_mean", kepler.eccentric_to_mean, (2.5, 0.3), (0, 1)),
    ("mean_to_true", kepler.mean_to_true, (2.5, 0.3), (0, 1)),
    ("true_to_mean", kepler.true_to_mean, (2.5, 0.3), (0, 1)),
    ("R1", frames.R1, (0.7,), (0,)),
    ("R3", frames.R3, (0.7,), (0,)),
    ("orbital_to_eci", frames.orbital_to_eci, (1.9, 1.7, 0.4), (0, 1, 2)),
    ("parallel_to_satellite", frames.parallel_to_satellite, (0.3, -0.2), (0, 1)),
    ("satellite_to_principal", frames.satellite_to_principal, (0.9,), (0,)),
    ("orbital_to_satellite", frames.orbital_to_satellite, (1.9, 1.7, 0.4, 0.3, -0.2), (2, 3)),
    ("orbital_to_principal", frames.orbital_to_principal, (1.9, 1.7, 0.4, 0.3, -0.2, 0.9),
     (2, 5)),
    ("parallel_to_principal", frames.parallel_to_principal, (0.3, -0.2, 0.9), (0, 2)),
    ("solar_pressure_Pa", srp.solar_pressure_Pa, (1.47e8,), (0,)),
    ("plate_force_N", srp.plate_force_N, (N_, S_, 2.0, 0.3, 0.4, 4.5e-6), (2, 3, 4, 5)),
    ("fuming_kuga_torque_Nm", srp.fuming_kuga_torque_Nm, (1.1,), (0,)),
    ("fuming_kuga_norm_Nm", srp.fuming_kuga_norm_Nm, (1.1,), (0,)),
    ("array_in_plane_force_N", srp.array_in_plane_force_N, (20.0, 0.2, 0.1, 0.3, 4.5e-6),
     (0, 1, 2, 3, 4)),
    ("gmst_rad", groundtrack.gmst_rad, (T0,), (0,)),
    ("local_mean_time_h", groundtrack.local_mean_time_h, (1.3, T0), (0, 1)),
    ("geodetic_to_ecef", groundtrack.geodetic_to_ecef, (-23.2, -45.9, 0.6), (0, 2)),
    ("geodetic_to_ecef lon", groundtrack.geodetic_to_ecef, (-23.2, -45.9, 0.6), (1,)),
    ("sun_position_km", sun.sun_position_km, (T0,), (0,)),
    ("sun_direction", sun.sun_direction, (T0,), (0,)),
    ("sun_distance_km", sun.sun_distance_km, (T0,), (0,)),
]
# Functions of vectors: one (3,) vector against a (1, 3) stack.
VECTOR_CASES = [
    ("plate_force_N", lambda n, s: srp.plate_force_N(n, s, 2.0, 0.3, 0.4, 4.5e-6), (N_, S_)),
    ("plate_torque_Nm", srp.plate_torque_Nm, ([0.5, -1.0, 2.0], [1e-6, 2e-6, -3e-6])),
    ("shadow_fraction", shadow.shadow_fraction, (R_SAT, [AU_KM * 0.6, -AU_KM * 0.7, 0.3e8])),
    ("rotate", frames.rotate, (frames.R3(0.3), [1.0, 2.0, 3.0])),
    ("ecef_to_geodetic", groundtrack.ecef_to_geodetic, (R_SAT,)),
]


def _flat(x):
    return [np.asarray(v, dtype=float).ravel() for v in (x if isinstance(x, tuple) else (x,))]


@pytest.mark.parametrize("name,func,args,which", SCALAR_CASES,
                         ids=[c.values[0] if hasattr(c, "marks") else c[0] for c in SCALAR_CASES])
def test_scalar_and_length_1_array_give_the_same_numbers(name, func, args, which):
    want = _flat(func(*args))
    for i in which:
        a = list(args)
        a[i] = np.array([a[i]]) if np.ndim(a[i]) == 0 else np.array([a[i]])
        got = _flat(func(*a))
        assert len(got) == len(want)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_array_equal(g, w, err_msg=f"{name}, argument {i} as [x]")


@pytest.mark.parametrize("name,func,args", VECTOR_CASES, ids=[c[0] for c in VECTOR_CASES])
def test_one_vector_and_a_stack_of_one_give_the_same_numbers(name, func, args):
    want = _flat(func(*args))
    for i in range(len(args)):
        a = list(args)
        a[i] = np.asarray(a[i], dtype=float)[None]
        for g, w in zip(_flat(func(*a)), want, strict=True):
            np.testing.assert_array_equal(g, w, err_msg=f"{name}, argument {i} stacked")


def test_propagators_scalar_time_and_length_1_array(tle):
    orb = KeplerOrbit.from_tle(tle)
    for run in (lambda t: orbit.sgp4_propagate(tle, t), orb.propagate):
        for x, y in zip(run(1234.5), run(np.array([1234.5])), strict=True):
            np.testing.assert_array_equal(x, y)
    for x, y in zip(orbit.sgp4_propagate(tle, T0), orbit.sgp4_propagate(tle, np.array([T0])), strict=True):
        np.testing.assert_array_equal(x, y)
    a1, a2 = orb.anomalies(60.0), orb.anomalies(np.array([60.0]))
    for k in a1:
        np.testing.assert_array_equal(a1[k], a2[k])
    r, v = orb.propagate(np.array([0.0, 60.0]))
    np.testing.assert_array_equal(groundtrack.teme_to_ecef(r[0], T0),
                                  groundtrack.teme_to_ecef(r[:1], np.array([T0]))[0])
    la, lo = groundtrack.subsatellite_points(r[:1], np.array([T0]))
    la1, lo1 = groundtrack.subsatellite_points(r[0][None], T0)
    np.testing.assert_array_equal(la, la1)
    np.testing.assert_array_equal(lo, lo1)


# --------------------------------------------------------------------------- issue 6 fixes
# Checks for the fixes of the gaps above that the cases above do not reach.


def test_non_finite_sgp4_output_is_a_propagation_error(tle, monkeypatch):
    # SGP4 can return NaN with error code 0; no time in range makes CBERS-4A's TLE do it,
    # so the run is replaced by one whose second state is NaN.
    def nan_state(self, s, t_utc=None):
        r = np.tile([7000.0, 0.0, 0.0], (s.size, 1))
        v = np.tile([0.0, 5.0, 5.0], (s.size, 1))
        v[1, 2] = np.nan
        return np.zeros(s.size, dtype=np.uint8), r, v
    monkeypatch.setattr(orbit.Sgp4Propagator, "state", nan_state)
    for run in (lambda t: orbit.sgp4_propagate(tle, t), lambda t: srp.torque_history(tle, t)):
        with pytest.raises(PropagationError, match=r"t\[1\] = .*non-finite") as info:
            run(np.array([0.0, 60.0, 120.0]))
        assert info.value.index == 1 and info.value.code is None
        assert info.value.seconds_since_epoch == 60.0


def test_seconds_and_dates_beyond_datetime64_ns_name_the_element(tle):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        for t in (np.array([0.0, 1e10]), np.array([-1e10, 0.0]), np.array([0, 2**62])):
            with pytest.raises(ValueError, match=r"^t: element \d is .* s from the TLE epoch"):
                orbit.sgp4_propagate(tle, t)
        # In datetime64[ns] but more than 292 years before a 2021 epoch: t - epoch would
        # overflow int64 nanoseconds (and wrap) rather than the date itself.
        t = np.array(["1680-01-01", "2021-01-01"], dtype="datetime64[D]")
        with pytest.raises(ValueError, match=r"^t: element 0 is 1680-01-01 from the TLE epoch"):
            KeplerOrbit.from_tle(tle).propagate(t)
    # The edges of datetime64[ns] itself (1677-09-21T00:12:43.145 .. 2262-04-11T23:47:16.854):
    # the first and last whole days inside pass, the days that cross the limits are refused.
    from cbers_srp.timeutil import as_datetime64_utc

    ok = as_datetime64_utc(np.array(["1677-09-22", "2262-04-11"], dtype="datetime64[D]"))
    assert ok.view(np.int64).tolist() == [-9223286400000000000, 9223286400000000000]
    for bad in ("1677-09-21", "2262-04-12"):
        with pytest.raises(ValueError, match="^when: element 0"):
            as_datetime64_utc(np.datetime64(bad, "D"), "when")
    for bad in (np.datetime64(2971 - 1970, "Y"), dt.datetime(3000, 1, 1, tzinfo=UTC),
                "3000-01-01T00:00:00.123456789012", np.datetime64(300, "M") + 12 * 1000):
        with pytest.raises(ValueError, match="^when: .*outside"):
            as_datetime64_utc(bad, "when")
    # More than 9 decimals: parsed to the nanosecond, not wrapped by a picosecond unit.
    assert str(as_datetime64_utc("2021-01-31T06:00:00.123456789012")[0]) == \
        "2021-01-31T06:00:00.123456789"


def test_ecef_to_geodetic_refuses_the_earths_centre():
    for r in ([0.0, 0.0, 0.0], [[7000.0, 0, 0], [30.0, 0.0, -20.0]]):
        with pytest.raises(ValueError, match=r"^r_ecef_km: element \d is .* km from the Earth's"):
            groundtrack.ecef_to_geodetic(r)
    # Just outside the 50 km limit on the polar axis the foot is the pole: h = z - b.
    b_km = 6378.137 * (1.0 - 1.0 / 298.257223563)
    lat, _, h = groundtrack.ecef_to_geodetic([0.0, 0.0, 60.0])
    assert abs(lat - 90.0) < 1e-9 and abs(h - (60.0 - b_km)) < 1e-3  # 1 m


def test_more_numbers_are_named():
    for call, name in [(lambda: groundtrack.local_mean_time_h("a", T0), "right_ascension_rad"),
                       (lambda: groundtrack.geodetic_to_ecef([1.0, 2.0], [1.0, 2.0, 3.0]),
                        "lat_deg"),
                       (lambda: kepler.eccentric_to_true(np.zeros(3), np.full(2, 0.1)), "E_rad"),
                       (lambda: kepler.newton_iterates(0.1, 0.1, n_steps="3"), "n_steps"),
                       (lambda: srp.first_harmonic([0.0, 2 * np.pi, 4 * np.pi], [1, 2, 3]),
                        "u_rad"),
                       (lambda: srp.plate_force_report_eq_5_5_N(N_, N_, 1.0, 0.5, 0.5, -1.0),
                        "pressure_Pa")]:
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            call()


def test_messages_print_numbers_not_numpy_reprs():
    """numpy 2 prints np.float64(0.5); the messages print the number."""
    calls = [lambda: kepler.solve_kepler(1.0, np.float64(1.5)),
             lambda: kepler.solve_kepler(1.0, 0.1, tol_rad=np.float64(np.nan)),
             lambda: frames.rotate(np.eye(3), [np.nan, 0, 0]),
             lambda: srp.plate_force_N(N_, S_, np.float64(-0.5), 0.1, 0.1, 4.5e-6),
             lambda: srp.solar_pressure_Pa(np.array([-1.0])),
             lambda: srp.plate_force_N(N_, S_, 1.0, np.float64(0.7), 0.31, 4.5e-6),
             lambda: KeplerOrbit(7000.0, np.float64(np.nan), 0, 0, 0, 0, 1e-3, T0),
             lambda: format_tle("X", 1, "", dt.datetime(2021, 1, 1, tzinfo=UTC), 98.0, 0, 0,
                                0, 0, 14.0, np.float64(np.inf)),
             lambda: shadow.shadow_fraction([7000.0, 0, np.inf], [AU_KM, 0, 0])]
    for call in calls:
        with pytest.raises(ValueError) as info:
            call()
        assert "np." not in str(info.value), str(info.value)


# --------------------------------------------------------------------------- issue 14
# The second round of hostile input: what the library accepted silently.

from cbers_srp import attitude  # noqa: E402
from cbers_srp.kepler import MAX_ANOMALY_RAD  # noqa: E402
from cbers_srp.timeutil import TimePrecisionWarning, as_datetime64_utc  # noqa: E402


@pytest.mark.parametrize("call, name", [
    (lambda: attitude.array_angle_rad([0.0, 0.0, 0.0]), "sun_body"),
    (lambda: attitude.array_angle_rad([[0.0, 0.6, 0.8], [0.0, 0.0, 0.0]]), "sun_body: element 1"),
    (lambda: attitude.sun_in_body(np.eye(3), [0.0, 0.0, 0.0]), "sun_dir"),
])
def test_zero_vectors_where_a_direction_is_needed_are_refused(call, name):
    with pytest.raises(ValueError, match=rf"^{name}\b.*zero vector"):
        call()


def test_a_tiny_sun_vector_still_has_its_direction():
    # atan2(-s_x, -s_z) (CBERS-4A's array): scale does not change the angle.
    s = np.array([0.6, 0.0, -0.8])
    assert attitude.array_angle_rad(s * 1e-300) == attitude.array_angle_rad(s) == \
        math.atan2(-0.6, 0.8)


def test_heights_through_the_earths_centre_are_refused():
    with pytest.raises(ValueError, match=r"^h_km: element 0 is -100000 km, at or below -6335.4 km"):
        groundtrack.geodetic_to_ecef(0.0, 0.0, -1e5)  # was x = -93,622 km
    with pytest.raises(ValueError, match=r"^h_km: element 1 .* -6399.6 km, .* latitude 90 deg"):
        groundtrack.geodetic_to_ecef([0.0, 90.0], 0.0, [0.0, -6400.0])
    # Deep but above the bound: the point is still the geodetic point asked for (1 m).
    r = groundtrack.geodetic_to_ecef(30.0, 20.0, -6000.0)
    lat, lon, h = groundtrack.ecef_to_geodetic(r)
    assert abs(lat - 30.0) < 1e-5 and abs(lon - 20.0) < 1e-5 and abs(h + 6000.0) < 1e-3


def test_mean_anomalies_beyond_float64_resolution_are_refused():
    # 2**33 rad: float64 spacing 2**-19 = 1.9e-6 rad, over the 1e-6 rad the module keeps.
    assert np.spacing(MAX_ANOMALY_RAD) > 1e-6 > np.spacing(np.nextafter(MAX_ANOMALY_RAD, 0))
    for call in (lambda: kepler.solve_kepler(1e20, 0.1),  # returned 1e20
                 lambda: kepler.solve_kepler([0.0, -MAX_ANOMALY_RAD], 0.1),
                 lambda: kepler.newton_iterates(1e20, 0.1),
                 lambda: kepler.mean_to_true(1e20, 0.1)):
        with pytest.raises(ValueError, match=r"^mean_anomaly_rad: .* rad is beyond \+-2\*\*33 rad"):
            call()
    for call, name in ((lambda: kepler.eccentric_to_true(1e20, 0.1), "E_rad"),
                       (lambda: kepler.eccentric_to_mean(-1e17, 0.1), "E_rad"),
                       (lambda: kepler.true_to_eccentric(1e20, 0.1), "f_rad"),
                       (lambda: kepler.true_to_mean(1e20, 0.1), "f_rad")):
        with pytest.raises(ValueError, match=rf"^{name}: .*lost to rounding"):
            call()
    # Just inside, Kepler's equation still holds to the spacing of M (9.5e-7 rad).
    m = MAX_ANOMALY_RAD - 1024.5
    e = kepler.solve_kepler(m, 0.3)
    assert abs((e - 0.3 * math.sin(e)) - m) <= 4 * np.spacing(m)


@pytest.mark.parametrize("call, name", [
    (lambda: frames.R3("0.1"), "angle_rad"),          # was R3(0.1)
    (lambda: frames.R1(True), "angle_rad"),
    (lambda: srp.fuming_kuga_torque_Nm("1"), "u_rad"),  # was the torque at u = 1 rad
    (lambda: srp.solar_pressure_Pa(["1.5e8"]), "sun_distance_km"),
    (lambda: kepler.solve_kepler(np.datetime64("2021-01-31"), 0.1), "mean_anomaly_rad"),
    (lambda: groundtrack.geodetic_to_ecef(0.0, "10"), "lon_deg"),
    (lambda: shadow.shadow_fraction(["7000", "0", "0"], [AU_KM, 0, 0]), "r_sat_km"),
    (lambda: shadow.eclipse_intervals(["2021-01-31T00:00"], ["1"]), "fraction"),
    (lambda: attitude.array_normal("0.5"), "array_angle"),
    # The torque options and the seasons' counter (issue 14, left for the geometry's branch).
    (lambda: environment.environment_torques(T.load_tle(), [0.0, 60.0], include=("gravity_gradient",),
                                             inertia_kg_m2=[["1", "0", "0"], ["0", "1", "0"],
                                                            ["0", "0", "1"]]), "inertia_kg_m2"),
    (lambda: environment.environment_torques(T.load_tle(), [0.0, 60.0], include=("magnetic",),
                                             residual_dipole_A_m2=["1", "0", "0"]),
     "residual_dipole_A_m2"),
    (lambda: spacecraft.check_inertia([[True, False, False]] * 3), "inertia_kg_m2"),
    (lambda: seasons.orbit_numbers(["350", "10"]), "arg_latitude_deg"),  # was orbits 0, 1
    (lambda: format_tle("X", 1, "", dt.datetime(2021, 1, 1, tzinfo=UTC), "98.0", 0, 0, 0, 0,
                        14.0), "inclination_deg"),
    # The book's facts (h10's cbers_srp.facts; each read strings as numbers before the merge).
    (lambda: facts.ascending_crossings([0.0, 1.0], ["-1", "1"], [0.0, 1.0]), "lat_deg"),
    (lambda: facts.westward_spacing_deg(["1", "3"]), "lon_deg"),
    (lambda: facts.local_maxima(["1", "3", "2"]), "y"),
    (lambda: facts.j2_node_rate_deg_day(7000.0, 0.0, "98"), "inc_deg"),
])
def test_strings_booleans_and_dates_are_not_numbers(call, name):
    with pytest.raises(ValueError, match=rf"^{name}: expected .*, got (a|an|the) "):
        call()


def test_the_facts_take_their_times_through_the_one_time_axis(tle):
    # facts.eclipses read seconds with np.asarray(float) and truncated them to nanoseconds;
    # now orbit.time_axis: strings refused as everywhere, float32 warned, seconds rounded.
    with pytest.raises(ValueError, match=r"^t: '0' is not an ISO 8601 date-time"):
        facts.eclipses(tle, ["0", "10"])
    with pytest.warns(TimePrecisionWarning, match=r"^t: float32 seconds"):
        facts.eclipses(tle, np.arange(0.0, 6000.0, 10.0, dtype=np.float32))


def test_float32_times_warn_how_much_precision_they_lost(tle):
    # float32 spaces 30 days (2.592e6 s, in [2**21, 2**22) s) by 2**-2 = 0.25 s.
    t32 = np.array([0.0, 1234.567, 30 * 86400.0 - 0.3], dtype=np.float32)
    with pytest.warns(TimePrecisionWarning, match=r"^t: float32 seconds are only 0.25 s apart "
                                                  r"at 2.592e\+06 s \(30 days\)"):
        r32, _ = orbit.sgp4_propagate(tle, t32)
    # The times used are exactly the float32 values (the upcast is exact) ...
    r64, _ = orbit.sgp4_propagate(tle, t32.astype(np.float64))
    np.testing.assert_array_equal(r32, r64)
    # ... which are up to 0.125 s off the times meant: kilometres along the orbit.
    meant, _ = orbit.sgp4_propagate(tle, np.array([0.0, 1234.567, 30 * 86400.0 - 0.3]))
    assert np.linalg.norm(r32[2] - meant[2]) > 0.1  # km
    with warnings.catch_warnings():
        warnings.simplefilter("error", TimePrecisionWarning)
        orbit.sgp4_propagate(tle, np.array([0.0, 4.0], dtype=np.float32))  # exact: no warning
        orbit.sgp4_propagate(tle, np.array([0.0, 60.0]))
    for run in (lambda: KeplerOrbit.from_tle(tle).propagate(t32), lambda: srp.torque_history(tle, t32)):
        with pytest.warns(TimePrecisionWarning, match="float32"):
            run()


@pytest.mark.parametrize("text, words", [
    ("60", r"'60' is not an ISO 8601 date-time"),      # was the year 60
    ("2021", r"not an ISO 8601 date-time"),            # a year alone
    ("2021-01", r"not an ISO 8601 date-time"),
    ("20210131", r"not an ISO 8601 date-time"),        # was the year 20,210,131
    ("now", r"not an ISO 8601 date-time"),
    ("", r"not an ISO 8601 date-time"),                # was NaT
    ("2021-13-01", r"not a valid date and time"),
    ("2016-12-31T23:59:60Z", r"is a leap second \(second 60\)"),
    ("2021-01-31T00:00:00+25:00", r"offset from UTC out of range"),
])
def test_string_times_must_be_iso_date_times(text, words, tle):
    with pytest.raises(ValueError, match=rf"^t: .*{words}"):
        orbit.sgp4_propagate(tle, text)
    with pytest.raises(ValueError, match=rf"^t: .*{words}"):
        sun.sun_position_km(np.array([text]))


def test_iso_strings_with_zone_or_offset_are_utc():
    want = np.datetime64("2021-01-31T04:00:00", "ns")
    for text in ("2021-01-31T04:00:00Z", "2021-01-31 04:00:00", "2021-01-31T06:00:00+02:00",
                 "2021-01-31T01:30-0230", "2021-01-31T04", " 2021-01-31T04:00:00.000000000z "):
        assert as_datetime64_utc(text)[0] == want, text
    got = as_datetime64_utc(np.array([["2021-01-31T06:00+02:00", "2021-01-31"]]))
    assert got.shape == (1, 2) and got[0, 0] == want
    assert str(as_datetime64_utc("2021-01-31T06:00:00.123456789012+01:00")[0]) == \
        "2021-01-31T05:00:00.123456789"
    with pytest.raises(ValueError, match="outside"):  # an offset does not wrap the range
        as_datetime64_utc("2262-04-11T23:47:16-01:00")


# Empty input (CONTRIBUTING.md): an empty array is valid input and gives an empty result;
# only a function that computes one answer from the elements (a fit) refuses it.
_E, _E3, _T0 = np.array([]), np.zeros((0, 3)), np.array([], dtype="datetime64[ns]")
EMPTY_CASES = [
    ("R3", lambda: frames.R3([]), (0, 3, 3)),
    ("rotate", lambda: frames.rotate(np.eye(3), []), (0, 3)),
    ("orbital_to_principal", lambda: frames.orbital_to_principal([], 0, 0, 0, 0, 0), (0, 3, 3)),
    ("solve_kepler", lambda: kepler.solve_kepler([], 0.1), (0,)),
    ("newton_iterates", lambda: kepler.newton_iterates([], 0.1, n_steps=2), (3, 0)),
    ("true_to_mean", lambda: kepler.true_to_mean([], 0.1), (0,)),
    ("nadir_frame", lambda: attitude.nadir_frame([], []), (0, 3, 3)),
    ("sun_in_body", lambda: attitude.sun_in_body(np.zeros((0, 3, 3)), _E3), (0, 3)),
    ("array_angle_rad", lambda: attitude.array_angle_rad([]), (0,)),
    ("array_normal", lambda: attitude.array_normal([]), (0, 3)),
    ("gmst_rad", lambda: groundtrack.gmst_rad([]), (0,)),
    ("teme_to_ecef", lambda: groundtrack.teme_to_ecef([], []), (0, 3)),
    ("ecef_to_geodetic", lambda: groundtrack.ecef_to_geodetic([])[0], (0,)),
    ("geodetic_to_ecef", lambda: groundtrack.geodetic_to_ecef([], []), (0, 3)),
    ("subsatellite_points", lambda: groundtrack.subsatellite_points([], [])[0], (0,)),
    ("local_mean_time_h", lambda: groundtrack.local_mean_time_h([], []), (0,)),
    ("shadow_fraction", lambda: shadow.shadow_fraction([], [AU_KM, 0, 0]), (0,)),
    ("eclipse_intervals", lambda: shadow.eclipse_intervals([], []), (0, 6)),  # was IndexError
    ("eclipse_intervals positions", lambda: shadow.eclipse_intervals(
        _T0, _E, r_sat_km=_E3, r_sun_km=[AU_KM, 0, 0]), (0, 6)),
    ("sun_position_km", lambda: sun.sun_position_km([]), (0, 3)),  # was numpy's "zero-size"
    ("sun_direction", lambda: sun.sun_direction(_T0), (0, 3)),
    ("sun_distance_km", lambda: sun.sun_distance_km([]), (0,)),
    ("plate_torque_Nm", lambda: srp.plate_torque_Nm([], []), (0, 3)),
    ("fuming_kuga_norm_Nm", lambda: srp.fuming_kuga_norm_Nm([]), (0,)),
    ("array_in_plane_force_N", lambda: srp.array_in_plane_force_N([], 0.1, 0.1, 0.1, 4.5e-6), (0,)),
    ("sgp4_propagate", lambda: orbit.sgp4_propagate(T.load_tle(), [])[0], (0, 3)),
    ("KeplerOrbit.propagate", lambda: KeplerOrbit.from_tle(T.load_tle()).propagate([])[0], (0, 3)),
    ("torque_history", lambda: srp.torque_history(T.load_tle(), []), (0, len(srp.TORQUE_HISTORY_COLUMNS))),
    ("orbit_numbers", lambda: seasons.orbit_numbers([]), (0,)),  # was [0]
    ("julian_date_utc", lambda: __import__("cbers_srp.timeutil").timeutil.julian_date_utc([])[0], (0,)),
    # the book's facts (cbers_srp.facts) and daily statistics
    ("node_right_ascension_deg", lambda: facts.node_right_ascension_deg([], []), (0,)),
    ("rtn_components", lambda: facts.rtn_components(_E3, _E3, []), (0, 3)),
    ("osculating_eccentricity", lambda: facts.osculating_eccentricity([], []), (0,)),
    ("ascending_crossings", lambda: facts.ascending_crossings([], [], [])[0], (0,)),
    ("local_maxima", lambda: facts.local_maxima([]), (0,)),
    ("j2_node_rate_deg_day", lambda: facts.j2_node_rate_deg_day([], [], []), (0,)),
    ("shadow_gap_deg", lambda: facts.shadow_gap_deg([], [AU_KM, 0, 0]), (0,)),
    ("eclipses", lambda: facts.eclipses(T.load_tle(), []), (0, 7)),
    ("whole_days", lambda: seasons.whole_days(srp.torque_history(T.load_tle(), [])),
     (0, len(srp.TORQUE_HISTORY_COLUMNS))),
]


@pytest.mark.parametrize("call, shape", [c[1:] for c in EMPTY_CASES], ids=[c[0] for c in EMPTY_CASES])
def test_empty_input_gives_an_empty_result(call, shape):
    assert np.shape(call()) == shape


def test_fits_refuse_empty_input_naming_the_argument():
    import pandas as pd

    with pytest.raises(ValueError, match=r"^u_rad: fitting m, a and b needs at least 3 samples, got 0"):
        srp.first_harmonic([], [])
    with pytest.raises(ValueError, match=r"^history: expected a torque_history table, it lacks "
                                         r"the column\(s\) arg_latitude_deg, Nx_Nm"):
        srp.fuming_kuga_comparison(pd.DataFrame())  # was KeyError
    with pytest.raises(ValueError, match=r"^history: fitting m, a and b needs at least 3 rows, got 0"):
        srp.fuming_kuga_comparison(srp.torque_history(T.load_tle(), []))


def _low_tle(eccentricity):
    return read_tles(format_tle("LOW", 99002, "21001A", dt.datetime(2021, 1, 31, tzinfo=UTC), 98.0,
                                10.0, eccentricity, 20.0, 30.0, 14.8))[0]


def test_a_kepler_orbit_through_the_earth_is_refused_at_the_edge():
    """Was: 'r_sat_km: element 535 is 6306.716 km from Earth's centre, inside the Earth' from
    the shadow model, deep inside the run (issue 14, left for the geometry's branch).  Now every
    entry point of the one geometry pass refuses the elements first, naming them."""
    # Kepler's third law, independently: n = 14.8 rev/day, a = (mu / n^2)^(1/3) = 7007.46 km,
    # so e = 0.1 puts the perigee a (1 - e) at 6306.7 km, 71.4 km below the surface.
    n = 14.8 * 2.0 * math.pi / 86400.0
    a = (MU_EARTH_KM3_S2 / n ** 2) ** (1.0 / 3.0)
    assert abs(EARTH_RADIUS_KM - a * 0.9 - 71.4) < 0.05
    low = _low_tle(0.1)
    t = np.arange(0.0, low.period_s, 10.0)
    calls = (lambda: srp.torque_history(low, t, propagator="kepler"),
             lambda: environment.environment_torques(low, t, propagator="kepler"),
             lambda: seasons.year_history(low, days=1, propagator="kepler"),
             lambda: geometry.compute_geometry(low, t, propagator="kepler"))
    for call in calls:
        with pytest.raises(ValueError, match=r"^tle: the Kepler orbit \(LOW\) passes inside the "
                                             r"Earth: its perigee is 71\.4 km below the surface"):
            call()
    # The check can pass: a perigee 10 km above the surface runs the whole orbit.
    above = _low_tle(round(1.0 - (EARTH_RADIUS_KM + 10.0) / a, 7))
    hist = srp.torque_history(above, t, propagator="kepler")
    assert len(hist) == t.size and np.isfinite(hist.to_numpy()).all()
    assert orbit.check_above_earth(above).perigee_radius_km > EARTH_RADIUS_KM + 9.99
