# Independent truth (docs/validation.md): brush contact on a rolling foundation, foot on leg
# compliance; slips emerge (soap: a heel-strike slip). Not a committed bag: shoe-floor simulate.
name: truth_soap
description: independent truth model on soap (mu 0.15 / 0.09), 80 kg at 1.3 m/s, with camera
seed: 5
feet: [left]
steps: 2
subject: {mass_kg: 80.0, speed_m_s: 1.3}
gait: {kind: contact_truth}
floor: {contaminant: soap, mu_static: 0.15, mu_dynamic: 0.09}
sole: {thickness_m: 0.005, shore_a: 70}
sensors: {ft: {}, psecr: {}, camera: {}}
effects:
  - contact_pressure: {}
  - sensor_noise: {}
