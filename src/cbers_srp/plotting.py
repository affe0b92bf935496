"""The figure functions that the notebooks call.

Plotting imports the computing modules, never the other way round.  Each
function takes arrays that the computing modules produced, draws on a given
``matplotlib`` Axes (or makes one) and returns it; none computes physics.

A ``title`` is plain text, shown as written: it carries the satellite's name, which is data
(``SAT $\\frac{1}{$`` must neither raise nor turn into math), so every title goes through
:func:`cbers_srp.textsafe.mpl_text`; the axis labels this module writes itself may use
mathtext.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .constants import EARTH_RADIUS_KM
from .textsafe import mpl_text
from .torque_models import torque_model, torque_models

__all__ = [
    "draw_earth",
    "draw_triad",
    "plot_orbit_3d",
    "split_at_antimeridian",
    "plot_ground_track",
    "plot_triads",
    "plot_orbit_with_frames",
    "plot_newton_convergence",
    "plot_torque_component",
    "plot_torque_norm",
    "plot_torque_components",
    "plot_shadow_and_torque",
    "plot_spacecraft_3d",
    "plot_lines",
    "plot_environment_axes",
    "plot_orbit_3d_time",
    "plot_node_drift",
    "plot_position_difference",
    "plot_kepler_against_sgp4",
    "plot_seasons",
    "plot_impulse_per_orbit",
    "plot_body_and_inertial",
    "plot_secular_cyclic",
    "plot_wheel_momentum",
    "plot_dipole",
]

_AXIS_COLOURS = ("tab:red", "tab:green", "tab:blue")


def _ax3d(ax=None, figsize=(6.0, 6.0)):
    if ax is None:
        fig = plt.figure(figsize=figsize)
        ax = fig.add_subplot(projection="3d")
    return ax


def _equal_3d(ax, radius):
    for set_lim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        set_lim(-radius, radius)
    ax.set_box_aspect((1, 1, 1))


def draw_earth(ax, radius_km=EARTH_RADIUS_KM, n=24, **kw):
    """A wireframe sphere of Earth's equatorial radius, km."""
    lon = np.linspace(0, 2 * np.pi, 2 * n + 1)
    lat = np.linspace(-np.pi / 2, np.pi / 2, n + 1)
    x = radius_km * np.outer(np.cos(lat), np.cos(lon))
    y = radius_km * np.outer(np.cos(lat), np.sin(lon))
    z = radius_km * np.outer(np.sin(lat), np.ones_like(lon))
    kw = {"color": "tab:blue", "alpha": 0.25, "linewidth": 0.5} | kw
    ax.plot_wireframe(x, y, z, rstride=2, cstride=2, **kw)
    return ax


def draw_triad(ax, origin, rows, length, labels, colours=_AXIS_COLOURS, **kw):
    """Three arrows from ``origin`` along the rows of ``rows`` (unit vectors), labelled."""
    origin = np.asarray(origin, float)
    for vec, lab, col in zip(np.asarray(rows, float), labels, colours, strict=True):
        tip = origin + length * vec
        ax.quiver(*origin, *(length * vec), color=col, arrow_length_ratio=0.12, **kw)
        ax.text(*tip, lab, color=col)
    return ax


def plot_orbit_3d(r_eci_km, ax=None, title=None, label="orbit", earth=True, colour="tab:pink"):
    """The satellite's path in the inertial frame (report Figs 6.1 and 6.3), km.

    ``r_eci_km`` is ``(N, 3)``.  The ECI axes X (vernal equinox), Y, Z (north pole) are drawn
    from Earth's centre.
    """
    r = np.asarray(r_eci_km, float)
    ax = _ax3d(ax)
    if earth:
        draw_earth(ax)
    ax.plot(r[:, 0], r[:, 1], r[:, 2], color=colour, linewidth=0.8, label=label)
    ax.scatter(*r[0], color="k", s=12, label="epoch")
    _eci_axes(ax, r)
    if title:
        ax.set_title(mpl_text(title))
    ax.legend(loc="upper left", fontsize="small")
    return ax


def _eci_axes(ax, r_km):
    """The ECI axes X, Y, Z from Earth's centre, equal scales reaching past the path, km."""
    reach = 1.15 * np.max(np.linalg.norm(r_km, axis=1))
    draw_triad(ax, (0, 0, 0), np.eye(3), 0.9 * reach, ("X", "Y", "Z"))
    _equal_3d(ax, reach)
    ax.set_xlabel("X [km]")
    ax.set_ylabel("Y [km]")
    ax.set_zlabel("Z [km]")


def split_at_antimeridian(lon_deg, lat_deg, jump_deg=180.0):
    """Insert NaN where the longitude wraps, so a line plot does not streak across the map."""
    lon = np.asarray(lon_deg, float)
    lat = np.asarray(lat_deg, float)
    breaks = np.flatnonzero(np.abs(np.diff(lon)) > jump_deg) + 1
    return np.insert(lon, breaks, np.nan), np.insert(lat, breaks, np.nan)


def plot_ground_track(lat_deg, lon_deg, coastlines_xy, ax=None, title=None,
                      colour="tab:pink", linewidth=0.8, mark_start=True):
    """The sub-satellite points on a plate carrée map over real coastlines (report Figs 6.2, 6.4, 6.5).

    ``coastlines_xy`` is the NaN-separated ``(N, 2)`` lon/lat array of
    :func:`cbers_srp.coastlines.load_coastlines`.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(10, 5.2))
    xy = np.asarray(coastlines_xy, float)
    ax.plot(xy[:, 0], xy[:, 1], color="0.45", linewidth=0.5)
    lon, lat = split_at_antimeridian(lon_deg, lat_deg)
    ax.plot(lon, lat, color=colour, linewidth=linewidth)
    if mark_start:
        ax.plot(lon_deg[0], lat_deg[0], "o", color="k", markersize=4, label="epoch")
        ax.legend(loc="lower left", fontsize="small")
    ax.set_xlim(-180, 180)
    ax.set_ylim(-90, 90)
    ax.set_xticks(np.arange(-180, 181, 30))
    ax.set_yticks(np.arange(-90, 91, 30))
    ax.set_aspect("equal")
    ax.grid(True, linewidth=0.3)
    ax.set_xlabel("longitude [deg]")
    ax.set_ylabel("geodetic latitude [deg]")
    if title:
        ax.set_title(mpl_text(title))
    return ax


def plot_triads(triads, ax=None, reach=1.3, title=None):
    """Several labelled frames drawn from one origin.

    ``triads`` is a list of ``(rows, labels, colours, linestyle)``: ``rows`` are the frame's unit
    vectors in the drawing frame's components (a ``(3, 3)`` matrix whose rows are the axes, as
    every matrix of :mod:`cbers_srp.frames` is).
    """
    ax = _ax3d(ax, figsize=(5.5, 5.5))
    for rows, labels, colours, ls in triads:
        for vec, lab, col in zip(np.asarray(rows, float), labels, colours, strict=True):
            ax.plot([0, vec[0]], [0, vec[1]], [0, vec[2]], color=col, linestyle=ls, linewidth=2)
            ax.text(*(1.08 * vec), lab, color=col)
    _equal_3d(ax, reach)
    ax.set_xlabel("X")
    ax.set_ylabel("Y")
    ax.set_zlabel("Z")
    if title:
        ax.set_title(mpl_text(title))
    return ax


def plot_orbit_with_frames(r_eci_km, origins_km, frames_rows, ax=None, length_km=2500.0,
                           labels=("$x_s$", "$y_s$", "$z_s$"), title=None):
    """An orbit with a frame drawn at some of its points (e.g. the orbital frame, Sec. 3.5)."""
    ax = plot_orbit_3d(r_eci_km, ax=ax, title=title)
    for o, rows in zip(np.asarray(origins_km, float), np.asarray(frames_rows, float), strict=True):
        draw_triad(ax, o, rows, length_km, labels)
    return ax


def plot_newton_convergence(errors_rad, ax=None, title=None, floor=1e-16):
    """Newton-Raphson error |E_k - E| against the step k, one line per label.

    ``errors_rad`` maps a label to a 1-D array of errors (rad), element k after k steps.
    Zero errors are drawn at ``floor`` so that the log axis can show them.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.2))
    for label, err in errors_rad.items():
        err = np.maximum(np.asarray(err, float), floor)
        ax.semilogy(np.arange(err.size), err, marker="o", markersize=3, label=label)
    ax.axhline(1e-12, color="0.5", linestyle=":", linewidth=1)
    ax.text(0.2, 1.6e-12, "tolerance 1e-12 rad", color="0.4", fontsize="small")
    ax.set_xlabel("Newton-Raphson step k")
    ax.set_ylabel(r"$|E_k - E|$ [rad]")
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize="small")
    if title:
        ax.set_title(mpl_text(title))
    return ax


# --- torque histories (report Sec. 6.2; the simulation chapter and the command-line tool) ---

_AXES = ("x", "y", "z")


def _time_axis(history, x):
    if x == "t_s":
        return history["t_s"].to_numpy() / 60.0, "time since the start [min]"
    if x == "true_anomaly_deg":
        return history["true_anomaly_deg"].to_numpy(), "true anomaly f [deg]"
    if x == "arg_latitude_deg":
        return history["arg_latitude_deg"].to_numpy(), "argument of latitude u [deg]"
    raise ValueError(f"x: expected 't_s', 'true_anomaly_deg' or 'arg_latitude_deg', got {x!r}")


# The SRP chapter's two models under the names its figures have always used.
_SRP_LABELS = {"srp": "facet model", "fk": "Fuming & Kuga"}


def _model_curve(m, fk_label):
    """(registered model, label, line style) for a name of ``models=``: ``"facet"`` is the
    facet model, ``"srp"``; any registered torque works."""
    model = torque_model("srp" if m == "facet" else m)
    if model.name == "fk":
        return model, fk_label, "-"
    return model, _SRP_LABELS.get(model.name, model.label), "--"


def _plot_models(ax, history, x, models, column, ylabel, title, fk_label="Fuming & Kuga"):
    """One curve per model of the registry (:mod:`cbers_srp.torque_models`): its
    ``prefix + column``, sorted along ``x`` when it is an anomaly."""
    xs, xlabel = _time_axis(history, x)
    order = np.argsort(xs, kind="stable") if x != "t_s" else slice(None)
    for m in models:
        model, lab, style = _model_curve(m, fk_label)
        ax.plot(xs[order], history[model.column(column)].to_numpy()[order], style,
                linewidth=1.2, label=lab)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, linewidth=0.3)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    if len(models) > 1:
        ax.legend(fontsize="small")
    if title:
        ax.set_title(mpl_text(title))
    return ax


def plot_torque_component(history, axis, x="t_s", models=("fk",), ax=None, title=None):
    """One torque component against time or an anomaly (report Figs 6.6-6.8 and 6.11-6.13).

    ``history`` is a :func:`cbers_srp.srp.torque_history` DataFrame; ``axis`` is ``"x"``,
    ``"y"`` or ``"z"``; ``models`` picks ``"fk"`` (Fuming & Kuga, Eq. 5.12-5.14) and/or
    ``"facet"`` (the facet model with the sun-tracking array and the shadow).
    """
    if axis not in _AXES:
        raise ValueError(f"axis: expected one of {_AXES}, got {axis!r}")
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.6))
    return _plot_models(ax, history, x, models, f"N{axis}_Nm", f"$N_{axis}$ [N m]", title,
                        fk_label="Fuming & Kuga (Eq. 5.12-5.14)")


def plot_torque_norm(history, models=("fk",), x="t_s", ax=None, title=None):
    """The torque's norm |N| against time (report Fig. 6.10, with Eq. 6.2 squared as it must be)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.6))
    return _plot_models(ax, history, x, models, "N_norm_Nm", "|N| [N m]", title)


def plot_torque_components(history, models=("fk",), x="t_s", title=None):
    """Nx, Ny, Nz stacked, sharing the horizontal axis; returns the figure."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    for ax, a in zip(axes, _AXES, strict=True):
        plot_torque_component(history, a, x=x, models=models, ax=ax)
        if ax is not axes[-1]:
            ax.set_xlabel("")
    if title:
        fig.suptitle(mpl_text(title))
    fig.tight_layout()
    return fig


def plot_shadow_and_torque(history, ax=None, title=None):
    """The shadow fraction (1 sunlit, 0 umbra) and the facet torque's norm over the span."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.6))
    t_min = history["t_s"].to_numpy() / 60.0
    ax.plot(t_min, history["N_norm_Nm"].to_numpy(), color="tab:blue", label="|N| facet model")
    ax.set_xlabel("time since the start [min]")
    ax.set_ylabel("|N| [N m]", color="tab:blue")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    ax.grid(True, linewidth=0.3)
    ax2 = ax.twinx()
    ax2.fill_between(t_min, 0, 1 - history["shadow"].to_numpy(), color="0.2", alpha=0.2,
                     step="mid", label="Earth's shadow (1 - fraction of Sun seen)")
    ax2.set_ylim(0, 1.05)
    ax2.set_ylabel("shadow", color="0.3")
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize="small", loc="upper right")
    if title:
        ax.set_title(mpl_text(title))
    return ax


# --- SRP theory (report chapter 5) -------------------------------------------------------

def plot_spacecraft_3d(polygons_m, ax=None, title=None, sun_body=None, axes_length_m=3.0):
    """The facet model drawn in body axes: ``polygons_m`` is ``{name: (4, 3) corners, m}``
    (:meth:`cbers_srp.spacecraft.Spacecraft.polygons_m`).  Body axes from the centre of mass;
    an optional Sun direction (body axes) as a yellow arrow."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax = _ax3d(ax, figsize=(7, 6))
    colours = {"array": "tab:blue"}
    for name, corners in polygons_m.items():
        c = np.asarray(corners, float)
        is_array = name.startswith("array")
        ax.add_collection3d(Poly3DCollection(
            [c], facecolor=colours["array"] if is_array else "goldenrod",
            edgecolor="k", linewidth=0.5, alpha=0.55 if is_array else 0.35))
    draw_triad(ax, (0, 0, 0), np.eye(3), axes_length_m,
               ("$x_b$ (along track)", "$y_b$ (−orbit normal)", "$z_b$ (nadir)"))
    if sun_body is not None:
        s = np.asarray(sun_body, float)
        ax.quiver(*(1.6 * axes_length_m * s), *(-0.8 * axes_length_m * s), color="orange",
                  linewidth=2, arrow_length_ratio=0.2)
        ax.text(*(1.65 * axes_length_m * s), "to the Sun", color="darkorange")
    pts = np.concatenate([np.asarray(c) for c in polygons_m.values()])
    _equal_3d(ax, 1.1 * max(np.abs(pts).max(), axes_length_m))
    ax.set_xlabel("$x_b$ [m]")
    ax.set_ylabel("$y_b$ [m]")
    ax.set_zlabel("$z_b$ [m]")
    ax.invert_zaxis()  # nadir down
    if title:
        ax.set_title(mpl_text(title))
    return ax


def plot_lines(x, ys, xlabel, ylabel, ax=None, title=None, styles=None, logy=False, note=None):
    """Several labelled curves against one abscissa: ``ys`` maps a label to an array."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 4))
    for i, (label, y) in enumerate(ys.items()):
        style = styles[i] if styles else "-"
        (ax.semilogy if logy else ax.plot)(x, y, style, label=label, linewidth=1.4)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, linewidth=0.3)
    if len(ys) > 1:
        ax.legend(fontsize="small")
    if note:
        ax.text(0.01, 0.02, note, transform=ax.transAxes, fontsize="small", color="0.3")
    if title:
        ax.set_title(mpl_text(title))
    return ax


# --- the environmental torques (chapter 05) -----------------------------------------------

def plot_environment_axes(history, torques=None, x="t_s", title=None,
                          ylabel="$N_{axis}$ [N m]", logy=False):
    """Every torque of an :func:`cbers_srp.environment.environment_torques` table on one figure
    per body axis (three stacked panels), N m; returns the figure.  ``torques``: names of
    registered torques (:mod:`cbers_srp.torque_models`), by default every environmental one
    the table holds, each labelled with its registered label.  ``x="index"`` draws against
    the table's UTC index (e.g. :func:`cbers_srp.environment.daily_axis_max`)."""
    models = (torque_models(environmental=True) if torques is None
              else tuple(torque_model(k) for k in torques))
    fig, axes = plt.subplots(3, 1, figsize=(9, 8.5), sharex=True)
    if x == "index":
        xs, xlabel = history.index, "date (UTC)"
    else:
        xs, xlabel = _time_axis(history, x)
    for ax, a in zip(axes, _AXES, strict=True):
        for model in models:
            col = model.column(f"N{a}_Nm")
            if col in history:
                (ax.semilogy if logy else ax.plot)(xs, history[col].to_numpy(), linewidth=1.1,
                                                   label=model.label)
        ax.set_ylabel(ylabel.replace("{axis}", a))
        ax.grid(True, linewidth=0.3)
        if not logy:
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    axes[0].legend(fontsize="small", ncol=3, loc="upper right")
    axes[-1].set_xlabel(xlabel)
    if x == "index":
        fig.autofmt_xdate()
    if title:
        fig.suptitle(mpl_text(title))
    fig.tight_layout()
    return fig


# --- figures of the book that teach (issue 10): one panel per row, time in the legend ------

def plot_orbit_3d_time(r_eci_km, t_days, ax=None, title=None, earth=True, cmap="viridis",
                       elev_deg=90.0, azim_deg=-90.0):
    """The path in the inertial frame coloured by time (days since the start), so that a
    plane that turns (SGP4's node regression) shows as a fan of colours; km.  Seen by
    default from above the North Pole (``elev_deg`` 90), where a near-polar plane is a
    line through Earth and its turning a fan.  Returns the Axes; the colour bar is
    labelled ``days since the TLE epoch``."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    r = np.asarray(r_eci_km, float)
    t = np.asarray(t_days, float)
    if r.ndim != 2 or r.shape[1] != 3 or t.shape != (r.shape[0],):
        raise ValueError(f"r_eci_km, t_days: expected (N, 3) and (N,), got {r.shape} and {t.shape}")
    ax = _ax3d(ax, figsize=(7.0, 6.4))
    if earth:
        draw_earth(ax)
    segs = np.stack([r[:-1], r[1:]], axis=1)
    lc = Line3DCollection(segs, cmap=cmap, linewidth=0.7)
    lc.set_array(0.5 * (t[:-1] + t[1:]))
    ax.add_collection(lc)
    _eci_axes(ax, r)
    ax.view_init(elev=elev_deg, azim=azim_deg)
    from matplotlib.ticker import MaxNLocator
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    if abs(elev_deg) > 80.0:          # seen from above a pole, Z is edge-on: no Z ticks
        ax.set_zticks([])
        ax.set_zlabel("")
    cb = ax.figure.colorbar(lc, ax=ax, shrink=0.6, pad=0.1)
    cb.set_label("days since the TLE epoch")
    if title:
        ax.set_title(mpl_text(title))
    return ax


def plot_node_drift(t_days, raan_deg, secular_deg, kepler_deg, ax=None, title=None):
    """The right ascension of the ascending node against time: SGP4's osculating value
    (``raan_deg``), SGP4's secular line (``secular_deg``) and the two-body orbit's constant
    (``kepler_deg``), deg; all arrays of ``t_days``' shape (``kepler_deg`` may be a number)."""
    t = np.asarray(t_days, float)
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.8))

    def unwrap(a):
        return np.degrees(np.unwrap(np.radians(np.broadcast_to(np.asarray(a, float), t.shape))))

    ax.plot(t, unwrap(raan_deg), linewidth=1.0, label="SGP4, osculating")
    ax.plot(t, unwrap(secular_deg), "--", linewidth=1.2, label="SGP4, secular rate")
    ax.plot(t, unwrap(kepler_deg), ":", linewidth=1.6, label="two-body (Kepler)")
    ax.set_xlabel("days since the TLE epoch")
    ax.set_ylabel("right ascension of the node Ω [deg]")
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize="small")
    if title:
        ax.set_title(mpl_text(title))
    return ax


def plot_position_difference(t_h, dr_km, ax=None, title=None, logy=False):
    """|r_Kepler - r_SGP4| in km against hours since the epoch."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 3.6))
    (ax.semilogy if logy else ax.plot)(np.asarray(t_h, float), np.asarray(dr_km, float))
    ax.set_xlabel("time since the TLE epoch [h]")
    ax.set_ylabel("|r_Kepler − r_SGP4| [km]")
    ax.grid(True, which="both", linewidth=0.3)
    if title:
        ax.set_title(mpl_text(title))
    return ax


def plot_kepler_against_sgp4(orbits, dr_km, dN_Nm, sunlit, title=None, floor_Nm=1e-12):
    """Two stacked panels against the orbit count: the position difference (km) and the
    facet torque's difference (N m), the samples where both runs are sunlit in a second
    colour; returns the figure."""
    x = np.asarray(orbits, float)
    lit = np.asarray(sunlit, bool)
    dN = np.maximum(np.asarray(dN_Nm, float), floor_Nm)
    fig, axes = plt.subplots(2, 1, figsize=(8.5, 6.4), sharex=True)
    axes[0].semilogy(x, np.asarray(dr_km, float))
    axes[0].set_ylabel("|r_Kepler − r_SGP4| [km]")
    axes[1].semilogy(x, dN, ".", markersize=1.5, color="0.55", label="every sample")
    axes[1].semilogy(x[lit], dN[lit], ".", markersize=1.5, color="tab:orange",
                     label="both runs in sunlight")
    axes[1].set_ylabel("|N_Kepler − N_SGP4| [N m]")
    axes[1].set_xlabel("orbits since the TLE epoch")
    axes[1].legend(fontsize="small", markerscale=6)
    for ax in axes:
        ax.grid(True, which="both", linewidth=0.3)
    if title:
        fig.suptitle(mpl_text(title))
    fig.tight_layout()
    return fig


def plot_seasons(beta, orbits, daily, title=None):
    """Three stacked panels over the span: the beta angle (deg, a Series indexed by UTC),
    the eclipse per orbit (min; ``orbits`` from :func:`cbers_srp.seasons.per_orbit` with
    ``start``, ``umbra_s``, ``shadow_s``) and the daily mean and maximum of the facet
    torque's norm with Fuming-Kuga's daily mean (N m; :func:`cbers_srp.seasons.daily`,
    whole days only); returns the figure."""
    fig, axes = plt.subplots(3, 1, figsize=(8.5, 9.0), sharex=True)
    axes[0].plot(beta.index, beta.to_numpy())
    axes[0].set_ylabel("beta angle [deg]")
    axes[0].set_title("The Sun's angle to the orbit plane")
    axes[1].plot(orbits["start"], orbits["umbra_s"] / 60, label="umbra")
    axes[1].plot(orbits["start"], orbits["shadow_s"] / 60, "--", label="umbra + penumbra")
    axes[1].set_ylabel("eclipse per orbit [min]")
    axes[1].legend(fontsize="small")
    axes[2].plot(daily.index, daily["mean_N_Nm"], label="facet model, daily mean |N|")
    axes[2].plot(daily.index, daily["max_N_Nm"], label="facet model, daily max |N|")
    axes[2].plot(daily.index, daily["fk_mean_N_Nm"], "--", label="Fuming & Kuga, daily mean |N|")
    axes[2].set_ylabel("|N| [N m]")
    axes[2].set_xlabel("date (UTC)")
    axes[2].legend(fontsize="small")
    axes[2].ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    for ax in axes:
        ax.grid(True, linewidth=0.3)
    fig.autofmt_xdate()
    if title:
        fig.suptitle(mpl_text(title))
    fig.tight_layout()
    return fig


def plot_impulse_per_orbit(orbits, ax=None, title=None):
    """The angular impulse per orbit, N m s, of :func:`cbers_srp.seasons.per_orbit` (with
    its ``body_frame``): the facet model's and Fuming-Kuga's inertial impulse |dH| (what
    the wheels absorb), the facet model's body-axis sum |sum N_b dt| for contrast (not an
    impulse: the body turns) and its bound int |N| dt."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8.5, 3.8))
    ax.plot(orbits["start"], orbits["impulse_Nms"], label="facet model, |ΔH| (inertial)")
    ax.plot(orbits["start"], orbits["fk_impulse_Nms"], "--", label="Fuming & Kuga, |ΔH| (inertial)")
    ax.plot(orbits["start"], orbits["abs_impulse_Nms"], label="facet model, ∫|N| dt (bound)")
    ax.plot(orbits["start"], orbits["body_axis_sum_Nms"], ":",
            label="facet model, |∫N_b dt| in body axes (not an impulse)")
    ax.set_ylabel("angular impulse per orbit [N m s]")
    ax.set_xlabel("date (UTC)")
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize="small")
    ax.figure.autofmt_xdate()
    if title:
        ax.set_title(mpl_text(title))
    return ax


# --- the momentum budget (chapter 06, the command line) ----------------------------------------

def plot_body_and_inertial(t_s, torque_body_Nm, torque_inertial_Nm, title=None):
    """One torque over a span in body axes (top) and in inertial axes (bottom), N m,
    against minutes since the start (:func:`cbers_srp.momentum.inertial_torque_Nm`);
    returns the figure."""
    fig, axes = plt.subplots(2, 1, figsize=(8.5, 6.0), sharex=True)
    minutes = (np.asarray(t_s) - t_s[0]) / 60.0
    for ax, x, name, axis_names in ((axes[0], torque_body_Nm, "body axes", ("x_b", "y_b", "z_b")),
                                    (axes[1], torque_inertial_Nm, "inertial axes", ("X", "Y", "Z"))):
        for i, (lab, col) in enumerate(zip(axis_names, _AXIS_COLOURS, strict=True)):
            ax.plot(minutes, np.asarray(x)[:, i], color=col, label=f"$N_{{{lab}}}$")
        ax.set_ylabel(f"torque, {name} [N m]")
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
        ax.grid(True, linewidth=0.3)
        ax.legend(fontsize="small", loc="upper right")
    axes[1].set_xlabel("time since the start [min]")
    if title:
        fig.suptitle(mpl_text(title))
    fig.tight_layout()
    return fig


def plot_secular_cyclic(t_s, impulse_Nms, secular_Nms, cyclic_norms_Nms, title=None):
    """Top: the inertial angular impulse H (solid) and its secular part (dashed) of one
    torque, N m s, by component; bottom: |cyclic part| of each torque (``cyclic_norms_Nms``
    ``{label: (N,)}``), N m s; against hours since the start
    (:func:`cbers_srp.momentum.secular_cyclic`).  Returns the figure."""
    fig, axes = plt.subplots(2, 1, figsize=(8.5, 6.5), sharex=True)
    hours = (np.asarray(t_s) - t_s[0]) / 3600.0
    for i, (lab, col) in enumerate(zip("XYZ", _AXIS_COLOURS, strict=True)):
        axes[0].plot(hours, np.asarray(impulse_Nms)[:, i], color=col, label=f"$H_{lab}$")
        axes[0].plot(hours, np.asarray(secular_Nms)[:, i], "--", color=col, linewidth=0.9,
                     label=f"secular $H_{lab}$")
    axes[0].set_ylabel("angular impulse [N m s]")
    axes[0].legend(fontsize="small", ncol=2)
    for label, c in cyclic_norms_Nms.items():
        axes[1].plot(hours, c, label=label)
    axes[1].set_ylabel("|cyclic part| [N m s]")
    axes[1].set_xlabel("time since the start [h]")
    axes[1].legend(fontsize="small")
    for ax in axes:
        ax.grid(True, linewidth=0.3)
    if title:
        fig.suptitle(mpl_text(title))
    fig.tight_layout()
    return fig


def plot_wheel_momentum(table, prefixes=None, title=None):
    """The reaction wheels' momentum in body axes, N m s, against hours since the start,
    one panel per torque: ``hw_x``, ``hw_y``, ``hw_z`` and |h| from a
    :func:`cbers_srp.momentum.momentum_table` (columns ``t_s`` and ``{prefix}hw_*_Nms``;
    the command line's ``momentum.csv``).  ``prefixes``: ``{column prefix: label}``
    (default: every prefix of the table, labelled by itself).  Returns the figure."""
    if prefixes is None:
        found = [c[:-len("hw_norm_Nms")] for c in table.columns if str(c).endswith("hw_norm_Nms")]
        prefixes = {p: (p.rstrip("_") or "facets") for p in found}
    if not prefixes:
        raise ValueError("table: no wheel-momentum columns ({prefix}hw_norm_Nms)")
    fig, axes = plt.subplots(len(prefixes), 1, figsize=(8.5, 2.0 + 2.6 * len(prefixes)),
                             sharex=True, squeeze=False)
    t = np.asarray(table["t_s"], dtype=float)
    hours = (t - t[0]) / 3600.0
    for ax, (p, label) in zip(axes[:, 0], prefixes.items(), strict=True):
        for a, col in zip("xyz", _AXIS_COLOURS, strict=True):
            ax.plot(hours, table[f"{p}hw_{a}_Nms"], color=col, linewidth=1.0, label=f"$h_{a}$")
        ax.plot(hours, table[f"{p}hw_norm_Nms"], color="k", linewidth=1.6, label="|h|")
        ax.set_ylabel("wheel momentum [N m s]")
        ax.set_title(label, fontsize="medium")
        ax.grid(True, linewidth=0.3)
        ax.legend(fontsize="small", ncol=4, loc="upper left")
    axes[-1, 0].set_xlabel("time since the start [h]")
    if title:
        fig.suptitle(mpl_text(title))
    fig.tight_layout()
    return fig


def plot_dipole(t_s, dipoles_A_m2, limit_A_m2, ax=None, title=None):
    """|m| of the magnetorquer dipole of each law (``dipoles_A_m2`` ``{label: (N,)}``),
    A m^2, against hours since the start, with the assumed limit as a line (log scale);
    :func:`cbers_srp.dumping.dumping_budget`."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8.5, 3.8))
    hours = (np.asarray(t_s) - t_s[0]) / 3600.0
    for label, m in dipoles_A_m2.items():
        ax.semilogy(hours, m, label=label, linewidth=1.2)
    ax.axhline(limit_A_m2, color="k", linestyle="--", linewidth=1.0, label="assumed limit")
    ax.set_ylabel("|m| [A m²]")
    ax.set_xlabel("time since the start [h]")
    ax.grid(True, linewidth=0.3, which="both")
    ax.legend(fontsize="small")
    if title:
        ax.set_title(mpl_text(title))
    return ax
