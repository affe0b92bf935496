"""The International Geomagnetic Reference Field, IGRF-14 (Alken et al. 2021 for the method;
IAGA V-MOD, December 2024 for the coefficients), summed in vectorised form from the
coefficient file the package ships (``data/igrf/IGRF14.shc``, source in the README there).

The field is ``B = -grad V`` with ``V = a sum_n (a/r)^(n+1) sum_m (g_nm cos m phi +
h_nm sin m phi) P_n^m(cos theta)`` in geocentric spherical coordinates (Alken et al. 2021,
Eq. 1), a = 6371.2 km, P_n^m the Schmidt semi-normalised associated Legendre functions
(:func:`schmidt_legendre`), the Gauss coefficients interpolated linearly in time between
the 5-year models (the last interval with the secular variation, as the file's 2030
column holds it).  Positions in km, fields in nT, times UTC.
"""

from __future__ import annotations

import math
import pathlib
from typing import NamedTuple

import numpy as np

from ._validate import finite_array

__all__ = [
    "IGRF14_PATH",
    "ShcModel",
    "read_shc",
    "schmidt_legendre",
    "igrf_field_ecef_nT",
    "igrf_field_teme_nT",
    "IGRF_RADIUS_KM",
]

IGRF14_PATH = pathlib.Path(__file__).resolve().parent / "data" / "igrf" / "IGRF14.shc"
"""The IGRF-14 coefficient file shipped with the package (see its README.md)."""

IGRF_RADIUS_KM = 6371.2  # IGRF's reference radius a (Alken et al. 2021, Eq. 1)

_CHUNK = 256  # epochs per chunk: the (14, 14, 256) temporaries stay in cache


class ShcModel(NamedTuple):
    """A spherical-harmonic model read by :func:`read_shc`: the model times (int64 ns of
    UTC since 1970, (T,)), the degree n and order m of each coefficient (K,), and the Gauss
    coefficients g and h, nT, (T, K) (h = 0 for m = 0)."""

    times_ns: np.ndarray
    n: np.ndarray
    m: np.ndarray
    g: np.ndarray
    h: np.ndarray


def _year_ns(year: float) -> int:
    if year != int(year):
        raise ValueError(f"read_shc: model time {year} is not a whole year")
    return int(np.datetime64(f"{int(year):04d}-01-01", "ns").view(np.int64))


def read_shc(path=IGRF14_PATH) -> ShcModel:
    """Read an SHC coefficient file (the format of the IGRF's ``.shc`` release): ``#``
    comment lines, a line whose third number is the count of model times, a line of the
    times (decimal years, whole here), then one line per coefficient, ``n m`` and a value
    per time, with ``m < 0`` standing for h_n^|m|."""
    lines = [ln for ln in pathlib.Path(path).read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    ntimes = int(lines[0].split()[2])
    years = [float(x) for x in lines[1].split()]
    if len(years) != ntimes:
        raise ValueError(f"{path}: the header announces {ntimes} times, the next line holds {len(years)}")
    g: dict[tuple[int, int], np.ndarray] = {}
    h: dict[tuple[int, int], np.ndarray] = {}
    for ln in lines[2:]:
        parts = ln.split()
        n, m = int(parts[0]), int(parts[1])
        values = np.array([float(x) for x in parts[2:]])
        if values.size != ntimes:
            raise ValueError(f"{path}: coefficient ({n}, {m}) has {values.size} values, not {ntimes}")
        (g if m >= 0 else h)[(n, abs(m))] = values
    keys = sorted(g)
    zero = np.zeros(ntimes)
    return ShcModel(np.array([_year_ns(y) for y in years], dtype=np.int64),
                    np.array([k[0] for k in keys]), np.array([k[1] for k in keys]),
                    np.stack([g[k] for k in keys], axis=1),
                    np.stack([h.get(k, zero) for k in keys], axis=1))


def schmidt_legendre(theta_rad, n_max: int):
    """Schmidt semi-normalised associated Legendre functions P_n^m(cos theta) and their
    theta derivatives, for colatitudes ``theta_rad`` (N,): two dicts keyed by (n, m),
    0 <= m <= n <= ``n_max``, of (N,) arrays.

    Recursion on the normalised functions themselves (Langel 1987, Sec. 4.2.3; Wertz 1978,
    App. H, rewritten with the normalisation inside): P_0^0 = 1, P_1^1 = sin theta,
    ``P_n^n = sqrt((2n - 1) / (2n)) sin theta P_{n-1}^{n-1}`` (n >= 2) and, for n > m,
    ``P_n^m = [(2n - 1) cos theta P_{n-1}^m - sqrt((n - 1)^2 - m^2) P_{n-2}^m] /
    sqrt(n^2 - m^2)``; the derivatives by differentiating each step.  No Condon-Shortley
    phase (the geomagnetic convention).  (:func:`_legendre_table`, every order at once.)"""
    th = np.asarray(theta_rad, dtype=float)
    p, dp = _legendre_table(th.ravel(), n_max)
    shape = th.shape
    keys = [(n, m) for n in range(n_max + 1) for m in range(n + 1)]
    return ({k: p[k].reshape(shape) for k in keys}, {k: dp[k].reshape(shape) for k in keys})


def _legendre_table(th, n_max: int):
    """P_n^m and dP_n^m / dtheta as (n_max + 1, n_max + 1, N) arrays (zero for m > n): the
    recursion of :func:`schmidt_legendre`, each degree for every order in one step."""
    st, ct = np.sin(th), np.cos(th)
    size = (n_max + 1, n_max + 1, th.size)
    p, dp = np.zeros(size), np.zeros(size)
    p[0, 0] = 1.0
    for n in range(1, n_max + 1):
        k = 1.0 if n == 1 else math.sqrt((2 * n - 1) / (2 * n))
        p[n, n] = k * st * p[n - 1, n - 1]
        dp[n, n] = k * (st * dp[n - 1, n - 1] + ct * p[n - 1, n - 1])
        a, b = _RECURSION[n]
        # P_n^m for m < n from degrees n - 1 and n - 2 (P_{n-2}^{n-1} = 0: the zero row).
        p[n, :n] = a * (ct * p[n - 1, :n]) - b * p[n - 2, :n]
        dp[n, :n] = a * (ct * dp[n - 1, :n] - st * p[n - 1, :n]) - b * dp[n - 2, :n]
    return p, dp


def _recursion(n_max: int = 20):
    """The recursion's constants per degree n: a_m = (2n - 1) / sqrt(n^2 - m^2) and
    b_m = sqrt((n - 1)^2 - m^2) / sqrt(n^2 - m^2), m < n, as (n, 1) columns."""
    out = {}
    for n in range(1, n_max + 1):
        m = np.arange(n, dtype=float)
        d = np.sqrt(n * n - m * m)
        out[n] = (((2 * n - 1) / d)[:, None],
                  (np.sqrt(np.maximum((n - 1) ** 2 - m * m, 0.0)) / d)[:, None])
    return out


_RECURSION = _recursion()


_MODEL: dict = {}


def _model() -> ShcModel:
    if "igrf14" not in _MODEL:
        _MODEL["igrf14"] = read_shc(IGRF14_PATH)
    return _MODEL["igrf14"]


def _positions_and_times(r_km, name, t):
    from .timeutil import as_datetime64_utc

    r = np.atleast_2d(finite_array(r_km, name))
    if r.ndim != 2 or r.shape[1] != 3:
        raise ValueError(f"{name}: expected shape (N, 3) or (3,), got {np.shape(r_km)}")
    tt = as_datetime64_utc(t, "t").ravel()
    if tt.size == 1 and r.shape[0] > 1:
        tt = np.repeat(tt, r.shape[0])
    if tt.size != r.shape[0]:
        raise ValueError(f"t: {tt.size} times for {r.shape[0]} positions")
    return r, tt


def igrf_field_ecef_nT(r_ecef_km, t):
    """The IGRF-14 main field at Earth-fixed positions, nT, Earth-fixed Cartesian axes,
    ``(N, 3)``: Br, B_theta, B_phi of Alken et al. (2021) Eq. 1-2 in geocentric
    coordinates, turned to Cartesian with r_hat, theta_hat, phi_hat.  ``ValueError``
    outside 1900-2030, near the centre, or on the polar axis (where phi_hat is undefined)."""
    r, tt = _positions_and_times(r_ecef_km, "r_ecef_km", t)
    model = _model()
    tn = tt.view(np.int64)
    if np.any(tn < model.times_ns[0]) or np.any(tn > model.times_ns[-1]):
        first, last = (np.datetime64(int(x), "ns") for x in model.times_ns[[0, -1]])
        raise ValueError(f"t: IGRF-14 covers {np.datetime_as_string(first, unit='D')} to "
                         f"{np.datetime_as_string(last, unit='D')}")
    rho = np.hypot(r[:, 0], r[:, 1])
    rad = np.hypot(rho, r[:, 2])
    if np.any(rad < 1000.0):
        raise ValueError("r_ecef_km: the synthesis needs |r| well away from the centre")
    if np.any(rho < 1e-12 * rad):
        raise ValueError("r_ecef_km: on the polar axis B_phi's direction is undefined")
    out = np.empty((r.shape[0], 3))
    for i0 in range(0, r.shape[0], _CHUNK):
        i1 = min(i0 + _CHUNK, r.shape[0])
        if i1 - i0 == 1:  # one epoch twice: a sum over a (n, 1) array's rows runs pairwise
            out[i0] = _field_chunk(model, r[[i0, i0]], tn[[i0, i0]].astype(float))[0]
        else:
            out[i0:i1] = _field_chunk(model, r[i0:i1], tn[i0:i1].astype(float))
    return out


def _coefficient_grid(model: ShcModel):
    """g and h of every model time as (T, n_max + 1, n_max + 1) grids indexed [n, m]."""
    nmax = int(model.n.max())
    g = np.zeros((model.times_ns.size, nmax + 1, nmax + 1))
    h = np.zeros_like(g)
    g[:, model.n, model.m] = model.g
    h[:, model.n, model.m] = model.h
    return g, h


def _harmonics(phi, m_max: int):
    """cos(m phi) and sin(m phi), m = 0..m_max, (m_max + 1, N), by the angle-addition
    recurrence from cos phi and sin phi (two trigonometric calls, not 2 (m_max + 1))."""
    c, s = np.empty((m_max + 1, phi.size)), np.empty((m_max + 1, phi.size))
    c[0], s[0] = 1.0, 0.0
    c1, s1 = np.cos(phi), np.sin(phi)
    for m in range(1, m_max + 1):
        c[m] = c[m - 1] * c1 - s[m - 1] * s1
        s[m] = s[m - 1] * c1 + c[m - 1] * s1
    return c, s


def _sum_orders(a, b):
    """sum_m a[n, m] b[n, m] for (n, m, N) arrays: (n, N), the orders added in turn for
    every epoch (the same bits whatever the batch; the epochs are the contiguous axis)."""
    return np.add.reduce(a * b, axis=1)


def _field_chunk(model: ShcModel, r, tn):
    """B (N, 3), Earth-fixed Cartesian, nT: Alken et al. (2021) Eq. 1-2, summed over the
    orders of each degree with the Legendre table, the Gauss coefficients linear in time
    between the model's times (each interval's epochs together)."""
    times = model.times_ns.astype(float)
    i = np.clip(np.searchsorted(times, tn, side="right") - 1, 0, times.size - 2)
    w = (tn - times[i]) / (times[i + 1] - times[i])
    if "grid" not in _MODEL:
        _MODEL["grid"] = _coefficient_grid(model)
    gg, hh = _MODEL["grid"]
    x, y, z = r[:, 0], r[:, 1], r[:, 2]
    rho = np.hypot(x, y)
    rad = np.hypot(rho, z)
    theta = np.arctan2(rho, z)
    phi = np.arctan2(y, x)
    nmax = gg.shape[1] - 1
    p, dp = _legendre_table(theta, nmax)
    orders = np.arange(nmax + 1, dtype=float)[:, None]
    cm, sm = _harmonics(phi, nmax)                                    # cos m phi, sin m phi (M, N)
    scale = np.empty((nmax + 1, tn.size))                             # (a/r)^(n+2)
    ratio = IGRF_RADIUS_KM / rad
    np.multiply(ratio, ratio, out=scale[0])
    for n in range(1, nmax + 1):
        np.multiply(scale[n - 1], ratio, out=scale[n])
    # Per degree n: sum_m P (g cos + h sin), sum_m dP (g cos + h sin), sum_m m P (h cos - g sin),
    # with g = g_k + w (g_k+1 - g_k) at each epoch, k the interval of the model's times.
    sums = np.zeros((3, nmax + 1, tn.size))
    for k in np.unique(i):
        sel = slice(None) if np.all(i == k) else i == k
        c, s, ws = cm[None, :, sel], sm[None, :, sel], w[sel]
        g = gg[k][:, :, None] + (gg[k + 1] - gg[k])[:, :, None] * ws     # (n, m, N)
        h = hh[k][:, :, None] + (hh[k + 1] - hh[k])[:, :, None] * ws
        gc = g * c
        gc += h * s
        hs = h * c
        hs -= g * s
        hs *= orders[:, 0][None, :, None]
        pk, dpk = p[:, :, sel], dp[:, :, sel]
        for j, (a, b) in enumerate(((pk, gc), (dpk, gc), (pk, hs))):
            sums[j][:, sel] = _sum_orders(a, b)
    degree = np.arange(nmax + 1, dtype=float)[:, None]
    br = np.add.reduce(scale * (degree + 1.0) * sums[0], axis=0)
    bt = -np.add.reduce(scale * sums[1], axis=0)
    st = np.sin(theta)
    bp = -np.add.reduce(scale * sums[2], axis=0) / st
    ct = np.cos(theta)
    cp, sp = np.cos(phi), np.sin(phi)
    return np.stack([br * st * cp + bt * ct * cp - bp * sp,
                     br * st * sp + bt * ct * sp + bp * cp,
                     br * ct - bt * st], axis=1)


def igrf_field_teme_nT(r_teme_km, t):
    """The IGRF-14 field at TEME positions, nT, TEME axes, ``(N, 3)``: TEME -> Earth-fixed
    by GMST (:func:`cbers_srp.groundtrack.teme_to_ecef`, polar motion ignored), the field
    there (:func:`igrf_field_ecef_nT`), and back by the transpose rotation."""
    from .groundtrack import gmst_rad, teme_to_ecef

    r = np.atleast_2d(finite_array(r_teme_km, "r_teme_km"))
    if r.ndim != 2 or r.shape[1] != 3:
        raise ValueError(f"r_teme_km: expected shape (N, 3) or (3,), got {np.shape(r_teme_km)}")
    b = igrf_field_ecef_nT(teme_to_ecef(r, t), t)
    gm = gmst_rad(t)
    if gm.size == 1:
        gm = np.repeat(gm, r.shape[0])
    c, s = np.cos(gm), np.sin(gm)
    out = np.empty_like(b)
    out[:, 0] = c * b[:, 0] - s * b[:, 1]
    out[:, 1] = s * b[:, 0] + c * b[:, 1]
    out[:, 2] = b[:, 2]
    return out
