# Seed 001 heel slip: the first 400 ms of stance from the visco-elastic heel contact model,
# COF_A = 0.1 (WD-40-like contaminant), CM velocity 1.81 m/s -> ~0.08 m heel slide.
name: heel_slip
description: seed 001 heel slip, COF_A 0.1, CMV_x 1.81 m/s, hard sole
seed: 5
feet: [left]
steps: 1
subject: {mass_kg: 80.0, speed_m_s: 1.81}
gait: {kind: heel_slip}
floor: {contaminant: soap, mu_static: 0.1, mu_dynamic: 0.1}
sole: {thickness_m: 0.005, shore_a: 70}
sensors: {ft: {}, psecr: {}}
effects:
  - heel_contact: {cof_a: 0.1, cm_velocity_m_s: 1.81}
  - pressure: {cell_size_m: 0.01}
