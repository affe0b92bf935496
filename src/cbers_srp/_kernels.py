"""Element-wise helpers of the per-epoch pipeline (private module): sums written out left to
right, in place, so that a chunk of epochs gives the same bits as the whole span.

They take 1-D arrays of one length (the components of vectors, time on the only axis) and
never loop over epochs.
"""

from __future__ import annotations

import numpy as np

__all__ = ["sparse_dot", "norm_into", "deg360_into", "rotate3", "DEG_PER_RAD"]


def sparse_dot(coefs, comps):
    """``sum_i coefs[i] * comps[i]`` leaving out exact zeros and multiplying by +-1 exactly
    (a body face has one non-zero normal component: a third of the work); None when every
    coefficient is zero."""
    out = None
    for c, x in zip(coefs, comps, strict=True):
        c = float(c)
        if c == 0.0:
            continue
        term = x if c == 1.0 else (-x if c == -1.0 else c * x)
        out = term if out is None else out + term
    return out


def norm_into(out, x, y, z, tmp):
    """``out = sqrt(x^2 + y^2 + z^2)``, summed left to right, in place (``tmp``: scratch)."""
    np.multiply(x, x, out=out)
    out += np.multiply(y, y, out=tmp)
    out += np.multiply(z, z, out=tmp)
    np.sqrt(out, out=out)


DEG_PER_RAD = 180.0 / np.pi
"""np.degrees's own factor: x * DEG_PER_RAD is np.degrees(x), bit for bit, and faster."""


def deg360_into(out, x_rad, from_atan2=False, tmp=None):
    """Degrees in [0, 360) written into ``out``.  atan2's (-180, 180] needs only a shift of
    the negatives (``from_atan2``): 360 (d < 0) is added to every d (adding 0.0 leaves d as
    it is, and is faster than a masked add); other angles are reduced by remainder.
    ``tmp``: scratch of out's size."""
    np.multiply(x_rad, DEG_PER_RAD, out=out)
    if from_atan2:
        shift = np.less(out, 0.0)
        tmp = np.multiply(shift, 360.0, out=tmp)
        out += tmp
        if out.size and out.max() >= 360.0:  # a tiny negative angle rounds to 360
            out[out >= 360.0] = 0.0
    else:
        np.remainder(out, 360.0, out=out)


def rotate3(m, x):
    """``m @ x`` per epoch for a (3, 3, n) stack of matrices and a vector given as its
    three (n,) components: the three (n,) components of the product, summed left to right."""
    out = []
    for i in range(3):
        acc = m[i, 0] * x[0]
        acc += m[i, 1] * x[1]
        acc += m[i, 2] * x[2]
        out.append(acc)
    return out
