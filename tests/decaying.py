"""A made-up TLE whose orbit decays, for the tests of SGP4's errors (test_orbit,
test_geometry, test_workers): ``decaying_tle(bstar)``."""

import datetime as dt

from cbers_srp.tle import format_tle, read_tles


def decaying_tle(bstar: float = 0.5):
    """16.3 rev/day, 51.6 deg, with the drag term ``bstar`` (/earth radii): SGP4 gives up
    within the hour at 0.5, after about 3.7 days at 0.001."""
    text = format_tle("DECAYING TEST", 99999, "", dt.datetime(2021, 1, 31, tzinfo=dt.UTC),
                      51.6, 0.0, 0.001, 0.0, 0.0, 16.3, bstar)
    return read_tles(text)[0]
