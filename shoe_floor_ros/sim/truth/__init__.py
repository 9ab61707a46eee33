"""Independent truth model for validating the slip alerts (docs/validation.md).

Nothing here uses the detector's models: no log-normal x Legendre pressure, no beam-spring
network, no scripted slip schedule, no configured COF. A stance is a rigid-ish foot with a curved
sole rolling heel -> toe on a non-linear elastic foundation (:mod:`.foundation`), a brush of
bristle elements with static / kinetic (speed-dependent) Coulomb friction each (:mod:`.brush`),
and a foot mass driven through leg compliance by a walking shear demand (:mod:`.stance`). Partial
slip, global slip and re-sticking emerge from those mechanics. :mod:`.population` draws randomised
stances split by seed into a tuning and a test set; :mod:`.events` turns the foot's kinematics into
slip events; :mod:`.signals` gives the sensor readings.
"""
