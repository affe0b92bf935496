"""The SRP torque along an orbit (report chapter 5 and Sec. 6.2): :func:`torque_history`,
the table of the facet model's force and torque and the Fuming-Kuga torque for the same
epochs, on the geometry of :mod:`cbers_srp.geometry`.

The physics lives in one module each, and is re-exported here under the names the book
has always used (``srp.plate_force_N``, ``srp.fuming_kuga_torque_Nm``, ...):
:mod:`cbers_srp.plates` (the pressure, flat plates, the facet sums),
:mod:`cbers_srp.fuming_kuga` (Eq. 5.12-5.14 and what it implies) and
:mod:`cbers_srp.errata` (the report's formulas as printed, errors included).
"""

from __future__ import annotations

from ._validate import check_epochs
from .constants import SOLAR_CONSTANT_W_M2
from .errata import GEORGEVIC_K_REPORT, fuming_kuga_norm_report_eq_6_2, plate_force_report_eq_5_5_N
from .fuming_kuga import (FK_AMPLITUDE_NM, first_harmonic, fuming_kuga_comparison,
                          fuming_kuga_implied_array_area_m2, fuming_kuga_implied_lever_arm_m,
                          fuming_kuga_norm_Nm, fuming_kuga_torque_Nm)
from .geometry import DEFAULT_CHUNK_SIZE
from .plates import (array_in_plane_force_N, facet_force_torque_body, georgevic_constant_N,
                     plate_force_N, plate_torque_Nm, solar_pressure_Pa)
from .torque_table import profile_stages, run_torques, table_columns

__all__ = [
    "torque_history",
    "TORQUE_HISTORY_COLUMNS",
    "TORQUE_HISTORY_INCLUDE",
    "DEFAULT_CHUNK_SIZE",
    "PROFILE_STAGES",
    # re-exported physics (see the module docstring)
    "solar_pressure_Pa",
    "georgevic_constant_N",
    "GEORGEVIC_K_REPORT",
    "plate_force_N",
    "plate_force_report_eq_5_5_N",
    "plate_torque_Nm",
    "fuming_kuga_torque_Nm",
    "fuming_kuga_norm_Nm",
    "fuming_kuga_norm_report_eq_6_2",
    "FK_AMPLITUDE_NM",
    "first_harmonic",
    "array_in_plane_force_N",
    "fuming_kuga_implied_lever_arm_m",
    "fuming_kuga_implied_array_area_m2",
    "facet_force_torque_body",
    "fuming_kuga_comparison",
]

TORQUE_HISTORY_INCLUDE = ("srp", "fk")
"""The torques of :func:`torque_history` by default: the facet model and Fuming-Kuga."""

TORQUE_HISTORY_COLUMNS = table_columns(TORQUE_HISTORY_INCLUDE)
"""The columns of :func:`torque_history` with the default ``include``."""

PROFILE_STAGES = profile_stages(TORQUE_HISTORY_INCLUDE)
"""The stages :func:`torque_history`'s ``profile`` dict receives by default."""


def torque_history(tle, t, spacecraft=None, propagator="sgp4", shadow="conical",
                   chunk_size=DEFAULT_CHUNK_SIZE, solar_constant_W_m2=SOLAR_CONSTANT_W_M2,
                   profile=None, include=TORQUE_HISTORY_INCLUDE, *, env_step_s=None,
                   **options):
    """The SRP force and torque on a facet spacecraft along an orbit, and the Fuming-Kuga
    torque for the same epochs, as a ``pandas.DataFrame``.

    ``include`` names the torques of :mod:`cbers_srp.torque_models` to compute, each once,
    in the registry's order whatever the order given: by default ``("srp", "fk")``, the
    facet model and Fuming-Kuga; any of ``"albedo"``, ``"gravity_gradient"``, ``"aero"``,
    ``"magnetic"`` (or a torque registered since) adds its columns (``albedo_Nx_Nm``,
    ``gg_Nx_Nm``, ...), and ``options`` (``solar_activity``, ``residual_dipole_A_m2``,
    ``n_rings``, ``inertia_kg_m2``, ``drag_coefficient``, ...) go to the torque that
    declares them.  ``"fk"`` holds only for CBERS-4A's spacecraft: with another, leave it
    out (``include=("srp",)``).

    Parameters
    ----------
    tle : cbers_srp.tle.Tle (or the text of one TLE set)
    t : UTC ``numpy.datetime64`` values (1-D, sorted) or seconds since the TLE epoch
    spacecraft : cbers_srp.spacecraft.Spacecraft, default ``cbers4a()``
    propagator : ``"sgp4"`` (``tle.satrec()``, TEME) or ``"kepler"``
        (``orbit.KeplerOrbit.from_tle``, the report's two-body orbit)
    shadow : ``"conical"`` or ``"cylindrical"`` (``shadow.shadow_fraction``), or None for
        no shadow (fraction 1, as the report did)
    chunk_size : epochs per chunk (the time axis is processed in pieces of this size, so
        memory stays bounded; the result does not depend on it, bit for bit)
    solar_constant_W_m2 : S0 at 1 AU (default 1361; the report's 1353 is
        ``constants.SOLAR_CONSTANT_REPORT_W_M2``), an option of ``"srp"``
    profile : None, or a dict to which the wall time (s) of each stage is added
        (``PROFILE_STAGES`` for the default ``include``: ``setup``, ``sgp4`` or the Kepler
        propagation, ``sun``, ``shadow``, ``attitude`` with the Sun direction, the body
        axes, the array angle and the anomalies, ``columns`` the geometry's columns, one
        stage per torque, ``srp`` the facets and ``fk``, and ``assembly`` of the DataFrame);
        ``make bench`` uses it for the profile in ``benchmarks/results.md``
    env_step_s : with an environment torque in ``include``, the step of the coarse grid of
        its slowly varying inputs (:func:`cbers_srp.torque_table.run_torques`): None for
        each torque's default, 0 to evaluate them at every epoch

    Returns
    -------
    DataFrame indexed by UTC time (``DatetimeIndex`` named ``"time_utc"``) with the
    columns of ``TORQUE_HISTORY_COLUMNS`` by default: ``t_s`` (s since the TLE epoch),
    ``true_anomaly_deg`` f and ``arg_latitude_deg`` u (deg in [0, 360)), ``shadow`` (the
    fraction of the Sun's disc seen), ``array_angle_deg`` (the tracking angle,
    :mod:`cbers_srp.attitude`), ``sun_body_x/y/z`` (unit vector toward the Sun, body
    axes), ``Fx_N..Fz_N`` and ``Nx_Nm..Nz_Nm`` (facet-model force and torque about the
    centre of mass, body axes, shadow included), ``N_norm_Nm``, and ``fk_N*_Nm``
    (Eq. 5.12-5.14 at the same u) with ``fk_N_norm_Nm``.

    Method: the geometry once per epoch (:mod:`cbers_srp.geometry`: position and velocity,
    the Sun, the shadow fraction, the nadir body axes, the Sun in them, the array's
    tracking angle, f and u), then each torque on it (:mod:`cbers_srp.torque_models`:
    the pressure ``S0 (AU / d)^2 / c`` at the satellite-to-Sun distance d times the shadow
    fraction, Eq. 5.3-5.4; the facet forces, Eq. 5.5 with the specular coefficient
    corrected, and torques, Eq. 5.7, summed over facets), written chunk by chunk into the
    preallocated table (:mod:`cbers_srp.torque_table`): the peak memory is the table plus
    a few chunk-sized temporaries.  The run is computed in this process alone (``make bench``
    gives its CPU time over SGP4's); to use several cores, run independent runs in processes
    of their own.
    """
    check_epochs(t, "t")  # before the table of len(t) rows is allocated (issue 23 item 6)
    return run_torques(tle, t, include, spacecraft=spacecraft, propagator=propagator,
                       shadow=shadow, chunk_size=chunk_size, profile=profile,
                       env_step_s=env_step_s,
                       **({"solar_constant_W_m2": solar_constant_W_m2}
                          if solar_constant_W_m2 != SOLAR_CONSTANT_W_M2 else {}),
                       **options).table
