"""cbers_srp: the solar-radiation-pressure torque on CBERS-4A, from TLE to torque.

One topic per module (see ``book/design.md`` in the repository):
``constants``, ``tle``, ``kepler``, ``frames``, ``orbit``, ``groundtrack``, ``sun``,
``shadow``, ``spacecraft``, ``attitude``, ``geometry``, ``plates``, ``fuming_kuga``,
``errata``, ``albedo``, ``igrf``, ``torques``, ``torque_models``, ``torque_table``, ``srp``,
``environment``, ``seasons``, ``momentum``, ``dumping``, ``budget``, ``plotting``, ``cli``.
"""

__all__ = ["__version__"]

__version__ = "0.1.0"
