# Slip-and-stop on a soapy floor (seed 000 Sec. 4): slips from heel strike, stops after 130 ms
# (S ~ 20 %), RCOF = 0.1 during the slip, normal force drops during the slip.
name: slip_and_stop_soap
description: slip-and-stop, soap (mu 0.55 / 0.1), hard sole, 80 kg at 1.3 m/s
seed: 4
feet: [left]
steps: 2
subject: {mass_kg: 80.0, speed_m_s: 1.3}
gait: {kind: slip_and_stop}
floor: {contaminant: soap}
sole: {thickness_m: 0.005, shore_a: 70}
sensors: {ft: {}, psecr: {}}
effects:
  - pressure: {cell_size_m: 0.01}
  - friction: {}
  - sensor_noise: {force_std_n: 0.5, torque_std_n_m: 0.01, psecr_std_n: 0.1}
