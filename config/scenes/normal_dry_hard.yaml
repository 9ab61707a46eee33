# Normal walking on a dry floor, hard sole (seed 000 Sec. 4; Table 1 dry mu 1.05 / 0.75).
name: normal_dry_hard
description: normal walking, dry floor, hard sole (5 mm urethane, Shore 70A), 80 kg at 1.3 m/s
seed: 1
feet: [left]
steps: 2
subject: {mass_kg: 80.0, speed_m_s: 1.3}
gait: {kind: normal}
floor: {contaminant: dry}
sole: {thickness_m: 0.005, shore_a: 70}
sensors: {ft: {}, psecr: {}}
effects:
  - pressure: {cell_size_m: 0.01}
  - friction: {}
  - sensor_noise: {force_std_n: 0.5, torque_std_n_m: 0.01, psecr_std_n: 0.1}
