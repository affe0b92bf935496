"""cbers_srp.prose: numbers, units and words for the book's sentences."""

import math

import numpy as np
import pytest

from cbers_srp import prose
from cbers_srp.prose import MINUS, ClaimError


@pytest.mark.parametrize("x, sig, text", [
    (33.91, 3, "33.9"), (0.17, 2, "0.17"), (5831.83, 5, "5831.8"), (5831.83, 3, "5830"),
    (525601, 6, "525,601"), (12345.6, 5, "12,346"), (9.996, 3, "10.0"), (0.0999, 1, "0.1"),
    (4.64e-4, 3, "4.64 × 10⁻⁴"), (8.77e-6, 2, "8.8 × 10⁻⁶"), (2.5e6, 2, "2.5 × 10⁶"),
    (-0.5, 2, MINUS + "0.50"), (0.0, 3, "0"), (-0.0, 3, "0"), (1.0, 1, "1"),
])
def test_num_rounds_to_significant_figures(x, sig, text):
    assert prose.num(x, sig) == text


def test_num_reads_back_to_the_value_within_its_rounding():
    # The text, parsed back, is the value to half a unit in the last shown figure.
    rng = np.random.default_rng(1)
    for x in 10.0 ** rng.uniform(-2.9, 5.9, 500) * rng.choice([-1, 1], 500):
        for sig in (1, 2, 3, 4, 6):
            text = prose.num(x, sig).replace(MINUS, "-").replace(",", "")
            back = float(text)
            assert abs(back - x) <= 0.5 * 10.0 ** (math.floor(math.log10(abs(x))) - sig + 1) * (1 + 1e-9)


def test_sci_and_fixed():
    assert prose.sci(1.0e17, 3) == "1.00 × 10¹⁷"
    assert prose.sci(-2.5e-12, 2) == MINUS + "2.5 × 10⁻¹²"
    assert prose.fixed(-0.0001, 1) == "0.0"          # never -0.0
    assert prose.fixed(34.2449, 2) == "34.24"
    assert prose.fixed(-3.25, 1) == MINUS + "3.2"      # round half to even, as Python does
    assert prose.fixed(12345.0, 0) == "12,345"


def test_quantities_and_percentages():
    assert prose.qty(33.91, "min") == "33.9 min"
    assert prose.qty(24.2, "°") == "24.2°"           # degrees attach without a space
    assert prose.qty(1.0e-4, "N m", 2) == "1.0 × 10⁻⁴ N m"
    assert prose.qty(2.0, "s", decimals=2) == "2.00 s"
    assert prose.pct(0.352) == "35 %"
    assert prose.pct(0.352, 3) == "35.2 %"
    assert prose.pct(0.0) == "0 %"


@pytest.mark.parametrize("s, text", [
    (11.8, "11.8 s"), (2034.7, "33.9 min"), (5831.83, "97.2 min"), (7200.0, "2.00 h"),
    (3 * 86400.0, "3.00 days"), (365 * 86400.0, "365 days"),
])
def test_duration_picks_the_unit_that_reads_best(s, text):
    assert prose.duration(s) == text


def test_hms():
    assert prose.hms(5831.83, 1) == "1 h 37 min 11.8 s"
    assert prose.hms(5831.83) == "1 h 37 min 12 s"
    assert prose.hms(59.4) == "59 s"
    assert prose.hms(3600.0) == "1 h 0 min 0 s"
    with pytest.raises(ValueError, match="seconds"):
        prose.hms(-1.0)


def test_utc_rounds_to_the_second_and_never_shows_nanoseconds():
    t = np.datetime64("2021-01-31T01:24:20.828347485")
    assert prose.utc(t) == "2021-01-31 01:24:21 UTC"
    assert prose.utc(t, "m") == "2021-01-31 01:24 UTC"
    assert prose.utc(np.datetime64("2021-12-31T23:59:59.6")) == "2022-01-01 00:00:00 UTC"
    import pandas as pd
    assert prose.utc(pd.Timestamp("2021-01-31T06:00:00Z")) == "2021-01-31 06:00:00 UTC"
    assert prose.date("2021-01-31T23:59") == "2021-01-31"


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), None, "x"])
def test_a_page_never_shows_nan_or_infinity(bad):
    with pytest.raises(ValueError):
        prose.num(bad)
    with pytest.raises(ValueError):
        prose.qty(bad, "km")


def test_nat_is_refused():
    with pytest.raises(ValueError, match="NaT"):
        prose.utc(np.datetime64("NaT"))


def test_counts_in_words():
    assert [prose.number_word(n) for n in (0, 1, 7, 12, 13, 12345)] == \
        ["zero", "one", "seven", "twelve", "13", "12,345"]
    assert prose.count(7, "entry", "entries") == "seven entries"
    assert prose.count(1, "orbit") == "one orbit"
    assert prose.count(5403, "orbit") == "5403 orbits"
    assert [prose.times(n) for n in (1, 2, 3, 14)] == ["once", "twice", "three times", "14 times"]
    assert prose.join(["a"]) == "a"
    assert prose.join(["a", "b"]) == "a and b"
    assert prose.join(["a", "b", "c"], "or") == "a, b or c"


@pytest.mark.parametrize("ratio, words", [
    (0.17, "about a sixth of"),            # the 0.17: not an order of magnitude
    (0.5, "about half of"), (0.34, "about a third of"), (0.41, "41 % of"),
    (0.05, "5.0 % of"), (0.003, "1/330 of"), (1.05, "about the same as"), (0.95, "about the same as"),
    (1.5, "1.5 times"), (86.0, "86 times"), (2300.0, "about 2300 times"),
])
def test_factor_words_match_the_ratio(ratio, words):
    assert prose.factor(ratio) == words


@pytest.mark.parametrize("ratio, n", [(0.17, 0), (0.1, 1), (0.0999, 1), (86.0, 1), (9.99, 0),
                                      (10.0, 1), (100.0, 2), (0.0012, 2), (1.0, 0)])
def test_orders_of_magnitude_are_whole_decades(ratio, n):
    assert prose.orders_of_magnitude(ratio) == n


def test_claim_returns_a_true_sentence_and_fails_the_build_on_a_false_one():
    assert prose.claim(True, "four maxima per orbit") == "four maxima per orbit"
    with pytest.raises(ClaimError, match="four maxima per orbit.*found 3"):
        prose.claim(3 == 4, "four maxima per orbit", "found 3")
    assert prose.claim(np.bool_(True), "ok") == "ok"
    with pytest.raises(ValueError, match="one truth value"):
        prose.claim(np.array([True, False]), "ok")


def test_check_text_and_glue_refuse_what_a_page_must_not_show():
    assert prose.check_text("33.9 min") == "33.9 min"
    for bad in ("nan km", "NaT", "x is None", "inf"):
        with pytest.raises(ValueError):
            prose.check_text(bad)
    assert prose.check_text("infrared") == "infrared"   # a word, not a value
    with pytest.raises(ValueError, match="umbra"):
        prose.glue(umbra="nan min")


def test_satellite_name_for_a_sentence():
    class T:
        norad_id = 24876
        name = "NAVSTAR 43 (USA 132)   "
    assert prose.satellite(T) == "NAVSTAR 43"
    T.name = ""
    assert prose.satellite(T) == "NORAD 24876"


def test_sgp4_stop_says_where_a_span_was_cut_short():
    assert prose.sgp4_stop({"days": 30.0, "failure": None}) == ""
    failure = {"t_utc": np.datetime64("2020-10-01T22:58:05"), "days": 253.75, "code": 6,
               "reason": "mrt is less than 1.0 which indicates the satellite has decayed"}
    text = prose.sgp4_stop({"days": 252.75, "failure": failure})
    assert text == (", ending a day before SGP4 stops on 2020-10-01 (error 6: mrt is less than "
                    "1.0 which indicates the satellite has decayed)")
    assert ", 254 days after the epoch (error 6" in prose.sgp4_stop({"days": 252.75, "failure": failure},
                                                                     after_epoch=True)
    assert "ending 12.0 h before" in prose.sgp4_stop({"days": 253.25, "failure": failure})


def test_significant_shows_noise_as_zero():
    # rounding in a rotation matrix's entries (scale 1) and in an angle of a turn (360 deg)
    assert prose.significant(2.2e-16, 1.0) == 0.0
    assert prose.significant(1.4e-14, 360.0) == 0.0
    assert prose.significant(-3.6e-7, 360.0) == 0.0          # 1e-9 of a turn, exactly the edge
    assert prose.significant(3.7e-7, 360.0) == 3.7e-7
    assert prose.significant(-0.5, 1.0) == -0.5
    assert prose.significant(1e-6, 1.0, rel=1e-5) == 0.0
    for bad in ((float("nan"), 1.0, 1e-9), (1.0, float("inf"), 1e-9), (1.0, 1.0, 0.0)):
        with pytest.raises(ValueError):
            prose.significant(*bad)
