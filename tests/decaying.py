"""A made-up TLE whose orbit decays, for the tests of SGP4's errors (test_orbit,
test_geometry, test_workers, and test_rerun's failing book): ``decaying_tle(bstar)``, or its
text ``decaying_text(bstar)``."""

import datetime as dt

from cbers_srp.tle import format_tle, read_tles


def decaying_text(bstar: float = 0.5) -> str:
    """The TLE of :func:`decaying_tle`, as text (a name line and two lines)."""
    return format_tle("DECAYING TEST", 99999, "", dt.datetime(2021, 1, 31, tzinfo=dt.UTC),
                      51.6, 0.0, 0.001, 0.0, 0.0, 16.3, bstar)


def decaying_tle(bstar: float = 0.5):
    """16.3 rev/day, 51.6 deg, with the drag term ``bstar`` (/earth radii): SGP4 gives up
    within the hour at 0.5, after about 3.7 days at 0.001."""
    return read_tles(decaying_text(bstar))[0]
