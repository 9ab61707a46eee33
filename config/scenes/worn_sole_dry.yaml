# Seed 002 wear: the hard sole after 10 km of Archard wear (S1 k = 0.0085 mm^3/(N m), cap 0.2 mm
# per iteration), normal walking on a dry floor. Worn posterior heel tread carries less load.
name: worn_sole_dry
description: normal walking, dry floor, hard sole worn over 10 km (seed 002 Archard wear)
seed: 6
feet: [left]
steps: 1
subject: {mass_kg: 80.0, speed_m_s: 1.3}
gait: {kind: normal}
floor: {contaminant: dry}
sole: {thickness_m: 0.005, shore_a: 70}
sensors: {ft: {}, psecr: {}}
effects:
  - wear: {sliding_distance_m: 10000.0, max_wear_per_iteration_m: 0.0002}
  - pressure: {cell_size_m: 0.01}
  - packet_faults: {drop_probability: 0.02, dead_units: [5]}
