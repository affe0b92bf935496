"""cbers_srp.plotting: each figure function draws what it is given (the data on the axes is
the data passed in), labels its axes (with units), draws one panel per row, and refuses a
wrong choice with a clear error."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from cbers_srp import plotting  # noqa: E402
from cbers_srp.coastlines import load_coastlines  # noqa: E402
from cbers_srp.environment import environment_torques  # noqa: E402
from cbers_srp.spacecraft import cbers4a  # noqa: E402
from cbers_srp.srp import torque_history  # noqa: E402
from cbers_srp.tle import load_tle  # noqa: E402

TLE = load_tle()
HIST = torque_history(TLE, np.arange(0.0, 3000.0, 30.0))


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_split_at_antimeridian_breaks_the_line_where_the_longitude_wraps():
    lon, lat = plotting.split_at_antimeridian([170.0, 179.0, -179.0, -170.0], [1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(lon, [170.0, 179.0, np.nan, -179.0, -170.0])
    np.testing.assert_array_equal(lat, [1.0, 2.0, np.nan, 3.0, 4.0])


def test_ground_track_draws_the_track_over_the_coastlines():
    lon = np.array([0.0, 90.0, 179.0, -179.0])
    lat = np.array([0.0, 10.0, 20.0, 30.0])
    ax = plotting.plot_ground_track(lat, lon, load_coastlines(nan_separated=True), title="t")
    track = ax.get_lines()[1]
    np.testing.assert_array_equal(track.get_xdata(), [0.0, 90.0, 179.0, np.nan, -179.0])
    assert ax.get_xlim() == (-180.0, 180.0) and ax.get_title() == "t"


def test_orbit_3d_draws_the_positions_and_frames():
    r = np.array([[7000.0, 0.0, 0.0], [0.0, 7000.0, 0.0], [-7000.0, 0.0, 0.0]])
    ax = plotting.plot_orbit_3d(r, earth=False)
    x, y, z = ax.get_lines()[0].get_data_3d()
    np.testing.assert_array_equal(np.stack([x, y, z], axis=1), r)
    assert ax.get_xlim() == pytest.approx((-1.15 * 7000, 1.15 * 7000))
    ax = plotting.plot_orbit_with_frames(r, r[:1], np.eye(3)[None], length_km=100.0)
    assert len(ax.texts) >= 6  # X, Y, Z and the three labels of the frame drawn


def test_torque_plots_draw_the_table_columns():
    ax = plotting.plot_torque_component(HIST, "z", models=("fk", "facet"))
    lines = ax.get_lines()
    np.testing.assert_array_equal(lines[0].get_ydata(), HIST["fk_Nz_Nm"].to_numpy())
    np.testing.assert_array_equal(lines[1].get_ydata(), HIST["Nz_Nm"].to_numpy())
    np.testing.assert_allclose(lines[0].get_xdata(), HIST["t_s"].to_numpy() / 60.0)
    # Against an anomaly the points are sorted along it.
    ax = plotting.plot_torque_norm(HIST, x="arg_latitude_deg")
    xs = ax.get_lines()[0].get_xdata()
    assert np.all(np.diff(xs) >= 0) and ax.get_xlabel() == "argument of latitude u [deg]"
    fig = plotting.plot_torque_components(HIST, models=("fk",), title="three axes")
    assert len(fig.axes) == 3 and fig._suptitle.get_text() == "three axes"
    with pytest.raises(ValueError, match="^axis"):
        plotting.plot_torque_component(HIST, "w")
    with pytest.raises(ValueError, match="^x: expected"):
        plotting.plot_torque_norm(HIST, x="mean_anomaly_deg")
    with pytest.raises(ValueError, match="^include: unknown torque 'wind'"):
        plotting.plot_torque_norm(HIST, models=("wind",))


def test_shadow_and_torque_shades_the_shadow():
    ax = plotting.plot_shadow_and_torque(HIST)
    np.testing.assert_array_equal(ax.get_lines()[0].get_ydata(), HIST["N_norm_Nm"].to_numpy())
    assert len(ax.figure.axes) == 2  # the twin axis of the shadow


def test_environment_axes_one_curve_per_torque_present():
    env = environment_torques(TLE, np.arange(0.0, 600.0, 60.0), include=("srp", "magnetic"))
    fig = plotting.plot_environment_axes(env, logy=False)
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["direct SRP", "magnetic"]
    np.testing.assert_array_equal(fig.axes[2].get_lines()[1].get_ydata(), env["mag_Nz_Nm"].to_numpy())
    fig = plotting.plot_environment_axes(env, torques=("magnetic",))
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["magnetic"]


def test_spacecraft_lines_and_newton_convergence():
    polys = cbers4a().polygons_m(0.3)
    ax = plotting.plot_spacecraft_3d(polys, sun_body=np.array([0.0, -0.5, -np.sqrt(0.75)]))
    assert len(ax.collections) >= len(polys)
    ax = plotting.plot_lines(np.arange(3.0), {"a": np.ones(3), "b": np.arange(3.0)}, "x", "y",
                             note="n", logy=True)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["a", "b"]
    assert ax.get_yscale() == "log"
    ax = plotting.plot_newton_convergence({"e = 0.1": np.array([1e-3, 1e-9, 0.0])})
    np.testing.assert_array_equal(ax.get_lines()[0].get_ydata(), [1e-3, 1e-9, 1e-16])


def test_triads_and_earth():
    ax = plotting.plot_triads([(np.eye(3), ("x", "y", "z"), ("r", "g", "b"), "-")], title="f")
    assert len(ax.get_lines()) == 3 and ax.get_title() == "f"
    plotting.draw_earth(ax, n=4)
    assert len(ax.collections) == 1


def _units(label):
    return "[" in label and "]" in label


def test_orbit_3d_time_colours_the_path_by_time_and_looks_down_the_pole():
    t = np.linspace(0.0, 2.0, 201)
    r = 7000.0 * np.stack([np.cos(40 * t), np.sin(40 * t), 0 * t], axis=1)
    ax = plotting.plot_orbit_3d_time(r, t, title="x")
    lc = [c for c in ax.collections if c.get_array() is not None and len(c.get_array()) == 200][0]
    np.testing.assert_allclose(lc.get_array(), 0.5 * (t[1:] + t[:-1]))
    assert ax.elev == 90.0
    assert "days since the TLE epoch" in ax.figure.axes[-1].get_ylabel()
    with pytest.raises(ValueError, match="r_eci_km, t_days"):
        plotting.plot_orbit_3d_time(r[:, :2], t)


def test_node_drift_draws_three_unwrapped_lines():
    t = np.linspace(0.0, 10.0, 101)
    raan = (350.0 + 2.0 * t) % 360.0                     # wraps through 360
    ax = plotting.plot_node_drift(t, raan, 350.0 + 2.0 * t, 350.0)
    ys = [line.get_ydata() for line in ax.get_lines()]
    assert len(ys) == 3
    np.testing.assert_allclose(np.diff(ys[0]), 0.2, atol=1e-9)   # no 360-degree jump
    np.testing.assert_allclose(ys[2], 350.0)
    assert _units(ax.get_ylabel())


def test_kepler_against_sgp4_two_panels_and_sunlit_samples():
    x = np.arange(10.0)
    lit = x % 2 == 0
    fig = plotting.plot_kepler_against_sgp4(x, x + 1.0, np.zeros(10), lit)
    top, bottom = fig.axes
    np.testing.assert_allclose(top.get_lines()[0].get_ydata(), x + 1.0)
    every, sunlit = bottom.get_lines()
    np.testing.assert_allclose(every.get_ydata(), 1e-12)          # zeros drawn at the floor
    assert len(sunlit.get_xdata()) == lit.sum()
    assert all(_units(a.get_ylabel()) for a in fig.axes)


def test_seasons_one_panel_per_row():
    days = pd.date_range("2021-01-01", periods=5, freq="D")
    beta = pd.Series(np.arange(5.0), index=days)
    orbits = pd.DataFrame({"start": days, "umbra_s": 60.0 * np.arange(5), "shadow_s": 61.0 * np.arange(5)})
    daily = pd.DataFrame({"mean_N_Nm": np.ones(5), "max_N_Nm": 2 * np.ones(5),
                          "fk_mean_N_Nm": 3 * np.ones(5)}, index=days)
    fig = plotting.plot_seasons(beta, orbits, daily)
    assert len(fig.axes) == 3
    boxes = [a.get_position() for a in fig.axes]
    assert boxes[0].y0 > boxes[1].y0 > boxes[2].y0                # stacked, not side by side
    np.testing.assert_allclose(fig.axes[1].get_lines()[0].get_ydata(), np.arange(5.0))   # minutes
    assert all(_units(a.get_ylabel()) for a in fig.axes)


def test_impulse_and_position_difference():
    days = pd.date_range("2021-01-01", periods=4, freq="D")
    orbits = pd.DataFrame({"start": days, "impulse_Nms": [1, 2, 3, 4.0], "abs_impulse_Nms": [5, 6, 7, 8.0],
                           "fk_impulse_Nms": [0, 0, 0, 0.0]})
    ax = plotting.plot_impulse_per_orbit(orbits)
    np.testing.assert_allclose(ax.get_lines()[1].get_ydata(), [5, 6, 7, 8.0])
    assert _units(ax.get_ylabel())
    ax = plotting.plot_position_difference([0, 1, 2], [3, 4, 5])
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), [3, 4, 5])
    assert _units(ax.get_xlabel()) and _units(ax.get_ylabel())
