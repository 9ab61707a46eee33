# Benchmark scene: both feet, every effect except the camera (shoe-floor bench sim).
name: bench_full
description: both feet, 2 steps, every effect but the camera
seed: 7
feet: [left, right]
steps: 2
subject: {mass_kg: 80.0, speed_m_s: 1.3}
gait: {kind: delayed_slip}
floor: {contaminant: soap}
sole: {thickness_m: 0.005, shore_a: 70}
sensors: {ft: {}, psecr: {}}
effects:
  - pressure: {cell_size_m: 0.005}
  - friction: {}
  - sensor_noise: {}
  - packet_faults: {}
