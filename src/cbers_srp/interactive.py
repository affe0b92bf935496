"""Figures the reader can turn: plotly 3-D figures of the orbit, the frames and the facet model.

Each function computes with the package's own functions (``orbit``, ``sun``, ``shadow``,
``frames``, ``attitude``, ``srp.torque_history``, ``Spacecraft.polygons_m``) and only
draws: it returns a :class:`Turnable`, which holds the plotly figure (rotate, zoom, hover
for values, one slider) and a still matplotlib picture of the slider's first position, drawn
with :mod:`cbers_srp.plotting`, for print and for readers without JavaScript.

How a :class:`Turnable` shows itself (``_repr_mimebundle_``):

* ``text/html`` (the HTML book): a ``div`` that plotly draws into, the figure's JSON, a
  small script that draws it once ``window.Plotly`` is there, and the still picture as an
  ``<img>`` (a data URI), hidden once the figure is drawn and shown in print.  The plotly
  JavaScript itself is not in the output: the book's Sphinx extension
  (``book/_ext/plotly_assets.py``) copies it from the installed plotly package into the
  build and loads it once on each page that holds a figure.  Nothing comes from a CDN.
* ``application/vnd.plotly.v1+json`` (JupyterLab, through the lab extension in the plotly
  wheel) and ``image/png`` (the LaTeX builder, static viewers).

Frames: the orbit and frame figures are in the inertial frame of the propagator (TEME for
SGP4, the elements' frame for Kepler), km; the spacecraft figure is in body axes
(:mod:`cbers_srp.attitude`: x_b along track, y_b = -orbit normal, z_b nadir), m.
"""

from __future__ import annotations

import base64
import hashlib
import html
import io
import json
import warnings

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio

from . import attitude, frames, plotting, shadow, srp, sun
from ._validate import shown
from .constants import EARTH_RADIUS_KM
from .orbit import KeplerOrbit, PropagationRangeWarning, sgp4_propagate
from .spacecraft import Spacecraft, cbers4a
from .tle import _as_tle

__all__ = ["Turnable", "orbit_figure", "frames_figure", "spacecraft_figure", "PLOTLY_CONFIG",
           "HTML_CLASS", "figure_script"]

# The class that marks a figure in the page: book/_ext/plotly_assets.py looks for it to
# decide which pages load plotly.js, and tests/test_book_browser.py to find the figures.
HTML_CLASS = "cbers-turnable"
# No plotly logo (a link off the machine), no "edit in Chart Studio"; the figure follows
# the page's width.
PLOTLY_CONFIG = {"displaylogo": False, "responsive": True,
                 "modeBarButtonsToRemove": ["sendDataToCloud"]}
_HEIGHT_PX = 640
_AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")        # x, y, z: matplotlib's tab: colours
_SUN_COLOUR, _SHADOW_COLOUR = "#ff9f1c", "#555555"

_SCRIPT = """(function () {
  var id = %(id)s;
  function draw() {
    var box = document.getElementById(id);
    if (!box || !window.Plotly) return false;
    var spec = JSON.parse(box.querySelector('script.cbers-turnable-spec').textContent);
    Plotly.newPlot(box.querySelector('.cbers-turnable-plot'), spec.data, spec.layout, spec.config)
      .then(function () { box.classList.add('cbers-turnable-drawn'); });
    return true;
  }
  if (!draw()) window.addEventListener('load', draw);
})();"""


def figure_script(div_id: str) -> str:
    """The inline script of the figure whose ``<div>`` has ``div_id`` (the page checks tell
    the book's own scripts from any other by it)."""
    return _SCRIPT % {"id": json.dumps(div_id)}


class Turnable:
    """A plotly figure that the reader turns, with its still picture for print.

    ``figure``: the ``plotly.graph_objects.Figure``; ``static``: a matplotlib ``Figure``
    (rendered to PNG here and closed, so a notebook does not show it a second time) or PNG
    bytes; ``alt``: the picture's text alternative.  ``png`` holds the picture's bytes.
    """

    def __init__(self, figure: go.Figure, static, alt: str):
        if not isinstance(figure, go.Figure):
            raise ValueError(f"figure: expected a plotly.graph_objects.Figure, got {type(figure).__name__}")
        if isinstance(static, (bytes, bytearray)):
            png = bytes(static)
        elif hasattr(static, "savefig"):
            import matplotlib.pyplot as plt

            buf = io.BytesIO()
            static.savefig(buf, format="png", dpi=110, bbox_inches="tight")
            plt.close(static)
            png = buf.getvalue()
        else:
            raise ValueError("static: expected a matplotlib Figure or PNG bytes, got "
                             f"{type(static).__name__}")
        if not png.startswith(b"\x89PNG"):
            raise ValueError("static: the bytes are not a PNG image")
        self.figure, self.png, self.alt = figure, png, str(alt)

    def spec(self) -> dict:
        """The figure as plotly.js takes it: ``{"data", "layout", "config"}``."""
        fig = json.loads(pio.to_json(self.figure, validate=False, engine="json"))
        return {"data": fig.get("data", []), "layout": fig.get("layout", {}),
                "config": dict(PLOTLY_CONFIG)}

    def to_html(self) -> str:
        """The HTML fragment of the book (see the module docstring)."""
        spec = json.dumps(self.spec(), separators=(",", ":"), allow_nan=False)
        # Same figure, same id: a rebuild writes the same page.
        div_id = f"{HTML_CLASS}-{hashlib.sha1(spec.encode()).hexdigest()[:12]}"
        spec = spec.replace("</", "<\\/")   # no "</script>" inside the script element
        b64 = base64.b64encode(self.png).decode("ascii")
        return (f'<div class="{HTML_CLASS}" id="{div_id}">'
                f'<div class="cbers-turnable-plot"></div>'
                f'<img class="cbers-turnable-static" alt="{html.escape(self.alt)}" '
                f'src="data:image/png;base64,{b64}"/>'
                f'<script type="application/json" class="cbers-turnable-spec">{spec}</script>'
                f'<script>{figure_script(div_id)}</script></div>')

    def _repr_mimebundle_(self, include=None, exclude=None):
        spec = self.spec()
        return {"text/html": self.to_html(),
                "application/vnd.plotly.v1+json": spec,
                "image/png": base64.b64encode(self.png).decode("ascii"),
                "text/plain": f"<interactive figure: {self.alt}>"}

    def __repr__(self) -> str:
        return f"Turnable({self.alt!r})"


# --- checks at the edge -------------------------------------------------------------------

def _count(x, name: str, low: int, high: int) -> int:
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or not low <= x <= high:
        raise ValueError(f"{name}: expected a whole number from {low} to {high}, got {shown(x)}")
    return int(x)


def _positive(x, name: str, low: float = 0.0) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a real number, got {shown(x)}") from None
    if isinstance(x, bool) or not np.isfinite(v) or v < low:
        raise ValueError(f"{name}: expected a finite number >= {low:g}, got {shown(x)}")
    return v


# --- drawing pieces -----------------------------------------------------------------------

def _plain(a) -> list:
    """A float array as a JSON list with None for NaN (plotly's gap in a line).  Plain lists,
    not plotly's base64 arrays, so that the figure's first state and its slider steps hold
    data of one kind."""
    a = np.asarray(a, float)
    out = a.astype(object)
    out[np.isnan(a)] = None
    return out.tolist()


def _xyz(points) -> dict:
    p = np.asarray(points, float)
    return {"x": _plain(p[..., 0]), "y": _plain(p[..., 1]), "z": _plain(p[..., 2])}


def _earth(radius_km: float = EARTH_RADIUS_KM, n: int = 37) -> go.Surface:
    lon = np.linspace(0.0, 2.0 * np.pi, n)
    lat = np.linspace(-0.5 * np.pi, 0.5 * np.pi, (n + 1) // 2)
    x = radius_km * np.outer(np.cos(lat), np.cos(lon))
    y = radius_km * np.outer(np.cos(lat), np.sin(lon))
    z = radius_km * np.outer(np.sin(lat), np.ones_like(lon))
    return go.Surface(x=x, y=y, z=z, name="Earth", showscale=False, opacity=0.35,
                      colorscale=[[0, "#4f7fbf"], [1, "#4f7fbf"]], hoverinfo="skip",
                      showlegend=False)


def _columns(pieces) -> dict:
    """The ``x``, ``y``, ``z`` of several traces for one slider step, as plain lists."""
    return {c: [_plain(np.asarray(p, float)[..., i]) for p in pieces] for i, c in enumerate("xyz")}


def _segment(origin, tip) -> dict:
    return _xyz(np.array([origin, tip]))


def _axis_traces(origin, rows, length, labels, meanings, frame, dash="solid",
                 colours=_AXIS_COLOURS, width=5):
    """Three arrows (lines with their label at the tip), one trace each, in one legend group."""
    out = []
    for k, (vec, lab, meaning, col) in enumerate(zip(np.asarray(rows, float), labels, meanings, colours,
                                                       strict=True)):
        tip = np.asarray(origin, float) + length * vec
        out.append(go.Scatter3d(
            **_segment(origin, tip), mode="lines+text", text=["", lab], textposition="top center",
            textfont={"color": col}, line={"color": col, "width": width, "dash": dash},
            name=frame, legendgroup=frame, showlegend=k == 0,
            customdata=np.tile(vec, (2, 1)),
            hovertemplate=(f"{lab}: {meaning}<br>({frame})<br>components: "
                           "(%{customdata[0]:.4f}, %{customdata[1]:.4f}, %{customdata[2]:.4f})"
                           "<extra></extra>")))
    return out


def _slider(labels, data_updates, traces, prefix, layout_updates=None) -> dict:
    """One plotly slider whose step k applies ``data_updates[k]`` (``{"x": [...], ...}``, one
    entry per trace of ``traces``) with the ``update`` method."""
    steps = []
    for k, (label, data) in enumerate(zip(labels, data_updates, strict=True)):
        layout = layout_updates[k] if layout_updates else {}
        steps.append({"label": label, "method": "update", "args": [data, layout, list(traces)]})
    return {"active": 0, "steps": steps, "currentvalue": {"prefix": prefix},
            "pad": {"t": 30}, "len": 0.95, "x": 0.025}


def _scene(title_x, title_y, title_z, **extra) -> dict:
    scene = {"xaxis": {"title": {"text": title_x}}, "yaxis": {"title": {"text": title_y}},
             "zaxis": {"title": {"text": title_z}}, "aspectmode": "data"}
    scene.update(extra)
    return scene


def _layout(fig: go.Figure, title: str, scene: dict, slider: dict) -> None:
    # plotly.js reads a few HTML tags and entities in a title; the name in it is data.
    text = html.escape(title, quote=False)
    fig.update_layout(title={"text": text, "font": {"size": 14}, "x": 0.01}, scene=scene, sliders=[slider],
                      height=_HEIGHT_PX,
                      margin={"l": 0, "r": 0, "t": 70, "b": 0},
                      legend={"x": 0.0, "y": 1.0, "bgcolor": "rgba(255,255,255,0.6)"},
                      uirevision="keep")


def _round(a, decimals):
    return np.round(np.asarray(a, float), decimals)


# --- the orbit and the node's regression ---------------------------------------------------

def orbit_figure(tle=None, days: float = 360.0, every_days: float = 20.0,
                 points_per_orbit: int = 121, shadow_model: str = "conical") -> Turnable:
    """The orbit in 3-D over ``days`` days: one SGP4 orbit every ``every_days`` days from the
    TLE epoch, so that the plane's turn (the node's regression, J2) shows, TEME, km.

    The slider picks the day: it moves the Sun's direction (``sun.sun_direction``), that
    day's orbit and its part in Earth's shadow (``shadow.shadow_fraction`` < 1, umbra and
    penumbra), and the satellite at that orbit's start.  Hover gives the UTC time, |r| and
    the fraction of the Sun's disc seen.  Positions from ``orbit.sgp4_propagate`` (Vallado
    et al. 2006); report Figs 6.1 and 6.3 drew the Keplerian orbit, whose plane stays put.
    One TLE carried a year keeps the plane's orientation (its secular J2 rate) but not the
    along-track phase, so the range warning is silenced here.  ``tle`` defaults to the
    book's (:func:`cbers_srp.bookconfig.book_tle`).
    """
    tle = _book_tle(tle)
    days = _positive(days, "days")
    every = _positive(every_days, "every_days", low=1e-3)
    n_pts = _count(points_per_orbit, "points_per_orbit", 8, 2000)
    if days / every > 400:
        raise ValueError(f"days, every_days: {days:g} / {every:g} is more than 400 orbits to draw")
    day, t_utc, r, frac, s_dir = _orbit_samples(tle, days, every, n_pts, shadow_model)
    when = np.datetime_as_string(t_utc, unit="s").reshape(len(day), n_pts)
    radius = np.linalg.norm(r, axis=-1)
    reach = 1.15 * radius.max()

    def pieces(k):
        lit = frac[k] >= 1.0
        dark = ~lit
        # One sample either side of each switch, so that the two pieces join.
        lit_ext = lit | np.roll(lit, 1) | np.roll(lit, -1)
        dark_ext = dark | np.roll(dark, 1) | np.roll(dark, -1)
        cd = np.column_stack([when[k], _round(radius[k], 1), _round(frac[k], 3)]).tolist()
        sunlit = np.where(lit_ext[:, None], _round(r[k], 0), np.nan)
        shaded = np.where(dark_ext[:, None], _round(r[k], 0), np.nan)
        sun_tip = _round(np.array([[0.0, 0.0, 0.0], 0.95 * reach * s_dir[k]]), 0)
        return sunlit, shaded, sun_tip, _round(r[k, :1], 0), cd, [[when[k, 0]]] * 2

    hover = ("%{customdata[0]} UTC<br>|r| = %{customdata[1]} km<br>"
             "fraction of the Sun seen = %{customdata[2]}<extra></extra>")
    sunlit, shaded, sun_tip, sat, cd, sun_cd = pieces(0)
    everything = np.concatenate([r, np.full((len(day), 1, 3), np.nan)], axis=1).reshape(-1, 3)
    fig = go.Figure([_earth()])
    for tr in _axis_traces((0, 0, 0), np.eye(3), 0.9 * reach, ("X", "Y", "Z"),
                           ("vernal equinox", "90° east on the equator", "north pole"),
                           "ECI axes (TEME)"):
        fig.add_trace(tr)
    fig.add_trace(go.Scatter3d(**_xyz(_round(everything, 0)), mode="lines", name="every drawn orbit",
                               line={"color": "#bbbbbb", "width": 1.5}, hoverinfo="skip"))
    first = len(fig.data)
    fig.add_trace(go.Scatter3d(**_xyz(sunlit), mode="lines", name="that day's orbit, sunlit",
                               line={"color": "#e377c2", "width": 5}, customdata=cd,
                               hovertemplate=hover))
    fig.add_trace(go.Scatter3d(**_xyz(shaded), mode="lines", name="in Earth's shadow",
                               line={"color": "#222222", "width": 7}, customdata=cd,
                               hovertemplate=hover))
    fig.add_trace(go.Scatter3d(**_xyz(sun_tip), mode="lines+text", name="toward the Sun",
                               text=["", "Sun"], line={"color": _SUN_COLOUR, "width": 6},
                               textfont={"color": _SUN_COLOUR}, customdata=sun_cd,
                               hovertemplate="toward the Sun at %{customdata[0]} UTC<extra></extra>"))
    fig.add_trace(go.Scatter3d(**_xyz(sat), mode="markers", name="satellite at the orbit's start",
                               marker={"size": 5, "color": "black"}, customdata=cd[:1],
                               hovertemplate=hover))
    updates = []
    for k in range(len(day)):
        a, b, c, d, e, f = pieces(k)
        updates.append(_columns([a, b, c, d]) | {"customdata": [e, e, f, e[:1]]})
    labels = [str(np.datetime_as_string(t_utc[k * n_pts], unit="D")) for k in range(len(day))]
    name = tle.name.strip() or f"NORAD {tle.norad_id}"
    _layout(fig, f"{name}: one orbit every {every:g} days over {days:g} days (SGP4, TEME)",
            _scene("X [km]", "Y [km]", "Z [km]"),
            _slider(labels, updates, range(first, first + 4), "orbit starting (UTC): "))

    still = _orbit_still(r, 0.95 * reach * s_dir[0],
                         f"{name}: the orbit of {labels[0]}, and every {every:g} days over "
                         f"{days:g} days (SGP4)")
    return Turnable(fig, still, f"{name}: SGP4 orbits over {days:g} days with the Sun and the shadow")


def _orbit_samples(tle, days, every, n_pts, shadow_model):
    """orbit_figure's samples: the days drawn, and per day and point the UTC times, the SGP4
    positions (km, TEME), the fraction of the Sun seen; the Sun's direction at each orbit's
    start."""
    day = np.arange(0.0, days + 1e-9, every)
    t_s = (day[:, None] * 86400.0 + np.linspace(0.0, tle.period_s, n_pts)[None, :]).ravel()
    t_utc = tle.epoch_datetime64 + (t_s * 1e9).astype("timedelta64[ns]")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PropagationRangeWarning)
        r, _ = sgp4_propagate(tle, t_s)
    frac = shadow.shadow_fraction(r, sun.sun_position_km(t_utc), model=shadow_model)
    s_dir = sun.sun_direction(t_utc[::n_pts])                       # at each orbit's start
    return day, t_utc, r.reshape(len(day), n_pts, 3), frac.reshape(len(day), n_pts), s_dir


def _orbit_still(r, sun_tip_km, title):
    """The still picture of orbit_figure: the first orbit, the others in grey, the Sun's
    direction from Earth's centre to ``sun_tip_km``."""
    import matplotlib.pyplot as plt

    ax = plotting.plot_orbit_3d(r[0], title=title)
    for k in range(1, len(r)):
        ax.plot(r[k, :, 0], r[k, :, 1], r[k, :, 2], color="0.7", linewidth=0.5)
    ax.plot(*np.array([[0.0, 0.0, 0.0], sun_tip_km]).T, color=_SUN_COLOUR, linewidth=2)
    return plt.gcf()


# --- the frames of chapter 01 ----------------------------------------------------------------

def frames_figure(tle=None, steps: int = 36, length_km: float = 2500.0) -> Turnable:
    """The frames of the report's chapter 3 along one Keplerian orbit (``KeplerOrbit``), km:

    * the ECI axes X, Y, Z at Earth's centre (the elements' frame, TEME of epoch);
    * at the satellite, the orbital frame x_s, y_s, z_s (rows of ``frames.orbital_to_eci``,
      Eq. 3.9-3.10);
    * the satellite frame x, y, z of a spin axis along the orbit normal, right ascension
      alpha = Omega - 90 deg and declination delta = 90 deg - I (rows of
      ``frames.parallel_to_satellite``, Eq. 3.4; chapter 01, exercise 1);
    * the principal axes x*, y*, z* turned by theta = u about it (columns of
      ``frames.parallel_to_principal``, Eq. 3.22), which are the orbital axes;
    * the nadir-pointing body axes x_b, y_b, z_b (``attitude.nadir_frame``).

    The slider steps the argument of latitude u over the orbit in ``steps`` steps; hover
    gives each axis's unit vector in ECI components; a click on a legend entry hides a frame.
    """
    tle = _book_tle(tle)
    n = _count(steps, "steps", 2, 720)
    length = _positive(length_km, "length_km", low=1e-3)
    orbit = KeplerOrbit.from_tle(tle)
    t_k = np.linspace(0.0, orbit.period_s, n + 1)
    r_k, v_k = orbit.propagate(t_k)
    u_k = orbit.anomalies(t_k)["u_rad"]
    path, _ = orbit.propagate(np.linspace(0.0, orbit.period_s, 361))
    triads = _frame_triads(orbit, r_k, v_k, u_k)
    reach = 1.25 * (np.linalg.norm(path, axis=1).max() + length)
    fig = go.Figure([_earth()])
    for tr in _axis_traces((0, 0, 0), np.eye(3), 0.8 * reach, ("X", "Y", "Z"),
                           ("vernal equinox", "90° east on the equator", "north pole"), "ECI axes"):
        fig.add_trace(tr)
    fig.add_trace(go.Scatter3d(**_xyz(_round(path, 0)), mode="lines", name="orbit (Kepler)",
                               line={"color": "#e377c2", "width": 3}, hoverinfo="skip"))
    first = len(fig.data)
    sat_cd = np.column_stack([_round(np.degrees(u_k) % 360.0, 1),
                              _round(np.linalg.norm(r_k, axis=1), 1)])
    fig.add_trace(go.Scatter3d(**_xyz(_round(r_k[:1], 1)), mode="markers", name="satellite",
                               marker={"size": 5, "color": "black"}, customdata=sat_cd[:1],
                               hovertemplate="u = %{customdata[0]}°<br>|r| = %{customdata[1]} km"
                                             "<extra>satellite</extra>"))
    for frame, (rows, labels, meanings, dash) in triads.items():
        for tr in _axis_traces(r_k[0], rows[0], length, labels, meanings, frame, dash=dash):
            fig.add_trace(tr)
    updates = []
    for k in range(n + 1):
        segs, cds = [_round(r_k[k:k + 1], 1)], [sat_cd[k:k + 1].tolist()]
        for rows, *_ in triads.values():
            for vec in rows[k]:
                segs.append(_round(np.array([r_k[k], r_k[k] + length * vec]), 1))
                cds.append(np.tile(_round(vec, 6), (2, 1)).tolist())
        updates.append(_columns(segs) | {"customdata": cds})
    u_labels = [f"{np.degrees(u) % 360.0:.0f}°" for u in u_k]
    name = tle.name.strip() or f"NORAD {tle.norad_id}"
    _layout(fig, f"{name}: the frames of chapter 3 along one orbit",
            _scene("X [km]", "Y [km]", "Z [km]"),
            _slider(u_labels, updates, range(first, len(fig.data)), "argument of latitude u = "))
    marks = np.linspace(0, n, 5).astype(int)[:-1]
    ax = plotting.plot_orbit_with_frames(path, r_k[marks], triads["orbital frame (Eq. 3.10)"][0][marks],
                                         length_km=length,
                                         title=f"{name}: the orbital frame along one orbit")
    return Turnable(fig, ax.figure,
                    f"{name}: ECI, orbital, satellite, principal and body axes along one orbit")


def _frame_triads(orbit, r_k, v_k, u_k) -> dict:
    """frames_figure's four moving frames at the epochs k: {legend name: (rows (K, 3, 3) of
    each axis in ECI components, axis labels, their meanings, the line's dash)}."""
    alpha, delta = orbit.raan_rad - 0.5 * np.pi, 0.5 * np.pi - orbit.inclination_rad
    return {
        "orbital frame (Eq. 3.10)": (frames.orbital_to_eci(orbit.raan_rad, orbit.inclination_rad, u_k),
                                     ("x_s", "y_s", "z_s"),
                                     ("radial", "along the motion, in the orbit plane", "orbit normal"),
                                     "solid"),
        "satellite frame (Eq. 3.4)": (np.broadcast_to(frames.parallel_to_satellite(alpha, delta),
                                                      (len(u_k), 3, 3)),
                                      ("x", "y", "z"),
                                      ("toward the ascending node", "in the orbit plane",
                                       "spin axis (orbit normal)"), "dash"),
        "principal axes, θ = u (Eq. 3.22)": (
            np.swapaxes(frames.parallel_to_principal(alpha, delta, u_k), -1, -2),
                                            ("x*", "y*", "z*"),
                                            ("x turned by θ = u", "y turned by θ = u", "spin axis"),
                                            "dot"),
        "body axes, nadir pointing": (attitude.nadir_frame(r_k, v_k), ("x_b", "y_b", "z_b"),
                                      ("along track (roll)", "−orbit normal (pitch)", "nadir (yaw)"),
                                      "longdash"),
    }


# --- the CBERS-4A facet model ----------------------------------------------------------------

def spacecraft_figure(tle=None, steps: int = 36, spacecraft: Spacecraft | None = None,
                      shadow_model: str | None = "conical") -> Turnable:
    """The facet model in body axes (m) over one orbit from the TLE epoch (SGP4).

    The slider steps the time through the orbit (labelled with the argument of latitude u):
    it turns the Sun's direction in body axes, the solar array to its tracking angle
    (``Spacecraft.polygons_m``), greys the Sun arrow in Earth's shadow, and draws the
    facet-model SRP torque (its direction, scaled to its largest value over the orbit).
    Every number comes from one ``srp.torque_history`` call (Sun in body axes, array angle,
    shadow fraction, torque).  Hover on a facet gives its area and optical coefficients.
    """
    tle = _book_tle(tle)
    n = _count(steps, "steps", 2, 720)
    sc = cbers4a() if spacecraft is None else spacecraft
    if not isinstance(sc, Spacecraft):
        raise ValueError(f"spacecraft: expected a cbers_srp.spacecraft.Spacecraft, got {type(sc).__name__}")
    t_s = np.linspace(0.0, tle.period_s, n + 1)
    hist = srp.torque_history(tle, t_s, spacecraft=sc, shadow=shadow_model)
    s_b = hist[["sun_body_x", "sun_body_y", "sun_body_z"]].to_numpy()
    torque = hist[["Nx_Nm", "Ny_Nm", "Nz_Nm"]].to_numpy()
    alpha = np.radians(hist["array_angle_deg"].to_numpy())
    seen = hist["shadow"].to_numpy()
    u_deg = hist["arg_latitude_deg"].to_numpy()
    polys = [sc.polygons_m(a) for a in alpha]
    names = list(polys[0])
    extent = float(np.abs(np.concatenate(list(polys[0].values()))).max())
    arrow = 0.75 * extent
    n_max = float(np.linalg.norm(torque, axis=1).max()) or 1.0
    facet = {f.name: f for f in sc.facets}
    fig = go.Figure(_facet_meshes(polys[0], facet))
    for tr in _axis_traces((0, 0, 0), np.eye(3), 0.6 * extent, ("x_b", "y_b", "z_b"),
                           ("along track (roll)", "−orbit normal (pitch)", "nadir (yaw)"),
                           "body axes"):
        fig.add_trace(tr)
    first = len(fig.data)

    def moving(k):
        sun_seg = _round(np.array([2.4 * arrow * s_b[k], 1.2 * arrow * s_b[k]]), 6)
        tq = _round(np.array([[0.0, 0.0, 0.0], arrow * torque[k] / n_max]), 6)
        lit = seen[k] >= 1.0
        nowhere = np.full((2, 3), np.nan)
        info = [[round(float(u_deg[k]), 1), round(float(np.degrees(alpha[k])), 1),
                 round(float(seen[k]), 3), float(f"{np.linalg.norm(torque[k]):.4g}")]] * 2
        return (sun_seg if lit else nowhere), (nowhere if lit else sun_seg), tq, info

    hover = ("u = %{customdata[0]}°, array angle %{customdata[1]}°<br>"
             "fraction of the Sun seen %{customdata[2]}<br>|N| = %{customdata[3]} N m<extra></extra>")
    sun_lit, sun_dark, tq, info = moving(0)
    for seg, label, colour in ((sun_lit, "toward the Sun (sunlit)", _SUN_COLOUR),
                               (sun_dark, "toward the Sun (in Earth's shadow)", _SHADOW_COLOUR)):
        fig.add_trace(go.Scatter3d(**_xyz(seg), mode="lines+text", text=["Sun", ""], name=label,
                                   line={"color": colour, "width": 8}, textfont={"color": colour},
                                   customdata=info, hovertemplate=hover))
    fig.add_trace(go.Scatter3d(**_xyz(tq), mode="lines", name="SRP torque (direction, scaled)",
                               line={"color": "#9467bd", "width": 8}, customdata=info,
                               hovertemplate=hover))
    art = [i for i, nm in enumerate(names) if facet[nm].articulated]
    traces = art + [first, first + 1, first + 2]
    updates, titles = [], []
    for k in range(n + 1):
        sun_lit, sun_dark, tq, info = moving(k)
        arrays = [_round(polys[k][names[i]], 6) for i in art]
        updates.append(_columns(arrays + [sun_lit, sun_dark, tq])
                       | {"customdata": [[]] * len(art) + [info, info, info]})
        titles.append({"title.text": _sc_title(sc, u_deg[k], alpha[k], seen[k])})
    _layout(fig, _sc_title(sc, u_deg[0], alpha[0], seen[0]),
            _scene("x_b [m]", "y_b [m]", "z_b [m] (nadir)", zaxis={"autorange": "reversed",
                                                                  "title": {"text": "z_b [m] (nadir)"}}),
            _slider([f"{u:.0f}°" for u in u_deg], updates, traces, "argument of latitude u = ", titles))
    ax = plotting.plot_spacecraft_3d(polys[0], sun_body=s_b[0],
                                     title=f"{sc.name} facet model in body axes, u = {u_deg[0]:.0f}°")
    return Turnable(fig, ax.figure, f"{sc.name} facet model with its Sun-tracking array over one orbit")


def _facet_meshes(polygons, facet) -> list:
    """One Mesh3d per facet of ``polygons`` ({name: (4, 3) corners, m}), the array's blue, the
    body's gold; one legend entry for each; hover gives the facet's area and optics."""
    names = list(polygons)
    first_array = next((m for m in names if facet[m].articulated), None)
    meshes = []
    for nm in names:
        f, c = facet[nm], _round(polygons[nm], 6)
        is_array = f.articulated
        meshes.append(go.Mesh3d(
            **_xyz(c), i=[0, 0], j=[1, 2], k=[2, 3],
            name="solar array (turns about y_b)" if is_array else "body",
            legendgroup="array" if is_array else "body",
            showlegend=nm in (names[0], first_array),
            color="#1f4e9c" if is_array else "#d4a017", opacity=0.8 if is_array else 0.55,
            flatshading=True,
            hovertemplate=(f"{nm}: {f.area_m2:.2f} m², Cs = {f.specular:.2f}, Cd = {f.diffuse:.2f}"
                           "<extra></extra>")))
    return meshes


def _sc_title(sc, u_deg, alpha_rad, seen):
    where = ("in sunlight" if seen >= 1.0 else
             ("in umbra" if seen <= 0.0 else f"in penumbra ({seen:.2f} of the Sun)"))
    return (f"{sc.name} in body axes: u = {u_deg:.0f}°, array angle {np.degrees(alpha_rad):.0f}°, {where}")


def _book_tle(tle):
    if tle is None:
        from . import bookconfig

        return bookconfig.book_tle()
    return _as_tle(tle)
