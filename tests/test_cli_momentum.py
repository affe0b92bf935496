"""``cbers-srp simulate``'s momentum budget (issue 13): momentum.csv in every run, the
secular build-up per orbit in orbit_summary.csv and on stdout, the wheel-momentum figure;
checked against a second computation from torque.csv and the two-body orbit's nadir frame,
the Fuming-Kuga closed form pasted here, and issue 13's published values."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cbers_srp import cli
from cbers_srp import momentum as mo
from cbers_srp.atomic import MANIFEST_NAME, read_manifest
from cbers_srp.attitude import nadir_frame
from cbers_srp.budget import SUMMARY_KEYS
from cbers_srp.orbit import KeplerOrbit
from cbers_srp.tle import load_tle

from clirun import run

# Eq. 5.12-5.14 as printed (report ch. 5), N m.
A_FK, A_X, A_Z = 4.64e-4, 3.84e-6, 4.13e-6


def summary(folder) -> dict:
    with open(Path(folder) / "orbit_summary.csv", newline="") as f:
        return {row["key"]: row["value"] for row in csv.DictReader(f)}


@pytest.fixture(scope="module")
def kepler_orbit(tmp_path_factory):
    out = tmp_path_factory.mktemp("kepler")
    rc = cli.main(["simulate", "--orbits", "1", "--propagator", "kepler", "--out", str(out)])
    assert rc == 0
    return out


def test_every_run_writes_momentum_csv_and_the_figure(kepler_orbit):
    assert "momentum.csv" in cli.DATA_FILES and "wheel_momentum.png" in cli.FIGURES
    assert sorted(p.name for p in kepler_orbit.iterdir()) == sorted([*cli.OUTPUT_FILES, MANIFEST_NAME])
    assert read_manifest(kepler_orbit) == list(cli.OUTPUT_FILES)
    assert (kepler_orbit / "wheel_momentum.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_momentum_csv_is_the_inertial_impulse_of_torque_csv(kepler_orbit):
    # A second computation: the body torques of torque.csv, the nadir frame of the two-body
    # orbit (Kepler, the same elements), the trapezoid in inertial axes; to 1e-12 N m s.
    m = pd.read_csv(kepler_orbit / "momentum.csv", engine="python")
    tq = pd.read_csv(kepler_orbit / "torque.csv", engine="python")
    assert list(m.columns) == ["time_utc", *mo.momentum_columns(("", "fk_"))]
    assert len(m) == len(tq) == 584 and (m["time_utc"] == tq["time_utc"]).all()
    t = tq["t_s"].to_numpy()
    r, v = KeplerOrbit.from_tle(load_tle()).propagate(t)
    a = nadir_frame(r, v)
    for p in ("", "fk_"):
        n_b = tq[[f"{p}N{x}_Nm" for x in "xyz"]].to_numpy()
        n_i = np.einsum("nji,nj->ni", a, n_b)                        # A^T N_b
        h = np.vstack([np.zeros(3), np.cumsum(0.5 * (n_i[1:] + n_i[:-1]) * np.diff(t)[:, None], axis=0)])
        assert np.abs(m[[f"{p}H{x}_Nms" for x in "xyz"]].to_numpy() - h).max() < 1e-12
        hw = np.einsum("nij,nj->ni", a, h)                            # wheels: +A H
        assert np.abs(m[[f"{p}hw_{x}_Nms" for x in "xyz"]].to_numpy() - hw).max() < 1e-12
        assert np.abs(m[f"{p}hw_norm_Nms"] - m[f"{p}H_norm_Nms"]).max() < 1e-12


def test_summary_has_the_secular_build_up_per_orbit(kepler_orbit, capsys):
    s = summary(kepler_orbit)
    assert [k for k in s if k in SUMMARY_KEYS] == list(SUMMARY_KEYS)
    period = load_tle().period_s
    exact = period * (A_FK - 4.0 * (A_X + A_Z) / (3.0 * math.pi))
    assert float(s["fk_impulse_per_orbit_Nms"]) == pytest.approx(exact, abs=1e-4)
    assert float(s["facet_impulse_per_orbit_Nms"]) == pytest.approx(1.19, abs=0.005)   # issue 13
    assert int(s["momentum_orbits"]) == 1
    assert float(s["wheel_capacity_Nms"]) == mo.WHEEL_CAPACITY_NMS
    rate = float(s["facet_secular_rate_Nm"])
    assert float(s["facet_build_up_per_day_Nms"]) == pytest.approx(rate * 86400.0, rel=1e-12)
    fill = float(s["facet_time_to_capacity_secular_s"])
    assert fill == pytest.approx((25.0 - float(s["facet_cyclic_peak_Nms"])) / rate, rel=1e-12)
    assert s["facet_time_to_capacity_s"] == ""                   # not reached in one orbit


def test_no_shadow_gives_the_sunlit_build_up_and_stdout_says_it(tmp_path, capsys):
    rc, out, err = run(["simulate", "--orbits", "1", "--propagator", "kepler", "--no-shadow",
                        "--no-figures", "--out", tmp_path], capsys)
    assert rc == 0, err
    s = summary(tmp_path)
    assert float(s["facet_impulse_per_orbit_Nms"]) == pytest.approx(1.84, abs=0.005)  # issue 13
    line = next(ln for ln in out.splitlines() if ln.startswith("  momentum:"))
    assert "facets 1.84 N m s per orbit" in line and "FK 2.69" in line
    assert "wheels of 25 N m s (assumed) full in" in line


def test_a_span_without_a_whole_orbit_leaves_the_keys_empty(tmp_path, capsys):
    rc, out, err = run(["simulate", "--days", "0.02", "--no-figures", "--out", tmp_path], capsys)
    assert rc == 0, err
    s = summary(tmp_path)
    assert s["momentum_orbits"] == "0" and s["facet_impulse_per_orbit_Nms"] == ""
    assert float(s["facet_peak_wheel_Nms"]) > 0
    assert "momentum:   no whole orbit in the span" in out
    assert (tmp_path / "momentum.csv").is_file()


def test_help_names_momentum_csv(capsys):
    rc, text, _ = run(["simulate", "--help"], capsys)
    assert rc == 0
    assert "momentum.csv" in text and "wheel_momentum.png" in text and "N m s" in text
