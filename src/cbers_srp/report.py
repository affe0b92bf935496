"""What the report (Ribeiro 2021) prints, quoted for comparison.

These are not inputs of any computation: the notebooks and the errata page put
them beside what ``cbers_srp`` computes, so a reader sees where they agree.
Values as printed (decimal commas turned into points); units in the keys.
"""

__all__ = ["TABLE_4_1", "TABLE_6_2", "FUMING_KUGA_AMPLITUDE_NM", "STATED_ALTITUDE_KM", "FRAME_ERRATA"]


# Table 4.1 - nominal parameters of CBERS-4A (source: CBERS/INPE 2020).
TABLE_4_1 = {
    "altitude_km": 628.6,
    "inclination_deg": 97.89,
    "descending_node_local_time": "10:30",
    "repeat_cycle_days": 31,
    "revolutions_per_day": 14 + 25 / 31,  # printed "14 +25/31"
    "period_min": 97.25,
    "node_time_stability_min": 10,  # +-
    "adjacent_track_interval_days": 3,
    "equator_track_stability_km": 5,  # +-
}

# Table 6.2 - "results of the algorithm", as printed.  The apogee altitude row
# prints "97,9393°", the inclination of Table 6.1 (see the errata page).
TABLE_6_2: dict[str, float | str] = {
    "perigee_radius_km": 7001.586,
    "apogee_radius_km": 7003.718,
    "perigee_altitude_km": 623.586,
    "apogee_altitude_km": "97.9393 deg",
    "perigee_speed_km_s": 7.5458,
    "apogee_speed_km_s": 7.5435,
    "period": "1h 37m 11s",
}

# Eq. 5.12-5.14 coefficients (Fuming & Kuga 1999), N m.
FUMING_KUGA_AMPLITUDE_NM = 4.64e-4

# Sec. 7: "o CBERS e um satelite de orbita baixa com 778 km de altitude".
STATED_ALTITUDE_KM = 778.0

# Chapter 3: the printed entries (and the one printed claim, Eq. 3.13) that disagree with
# the products they stand for, each with the test in tests/test_frames.py that proves it
# (LaTeX, as the book shows them, shortened with \dots to the part that differs; the errata
# page gives each in full).  "entry": a matrix entry or unit vector as printed;
# "claim": a property the report states.
FRAME_ERRATA = (
    ("3.6a", "entry", r"e_x = +\sin\alpha\, e_X + \dots", r"e_x = -\sin\alpha\, e_X + \dots",
     "test_errata_eq_3_6a_e_x_sign"),
    ("3.8a", "entry", r"e_X = \dots - \sin\delta\sin\alpha\, e_y \dots",
     r"\dots - \sin\delta\cos\alpha\, e_y \dots", "test_errata_eq_3_8a_e_y_coefficient"),
    ("3.13", "claim", r"T = T^T = T^{-1}", r"T^T = T^{-1} \ne T", "test_errata_eq_3_13_not_symmetric"),
    ("3.16f", "entry", r"\dots]\,\sin\delta\cos u\sin I",
     r"\dots] + \sin\delta\cos u\sin I", "test_errata_eq_3_16f_missing_plus"),
    ("3.16h", "entry", r"\dots + \cos I", r"\dots + \cos\delta\cos I",
     "test_errata_eq_3_16h_missing_cos_delta"),
    ("3.16i", "entry", r"\dots]\cos I", r"\dots] + \sin\delta\cos I",
     "test_errata_eq_3_16i_missing_sin_delta_term"),
    ("3.21h", "entry", r"A_{32} = +T^*_{31}\sin\theta + \dots", r"A_{32} = -T^*_{31}\sin\theta + \dots",
     "test_errata_eq_3_21h_sign"),
)
