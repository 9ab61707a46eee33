# Delayed slip on a soapy floor (seed 000 Sec. 4): partial slip from S = 8 %, global slip 70 ms
# after heel strike with RCOF = mu_soap_dyn = 0.1, slip ends at 45 % of stance; the normal force
# drops during the slip. The only committed bag with camera frames (256 px, PNG).
name: delayed_slip_soap
description: delayed slip, soap (mu 0.55 / 0.1), hard sole, 80 kg at 1.3 m/s, with camera
seed: 3
feet: [left]
steps: 1
subject: {mass_kg: 80.0, speed_m_s: 1.3}
gait: {kind: delayed_slip}
floor: {contaminant: soap}
sole: {thickness_m: 0.005, shore_a: 70}
sensors:
  ft: {}
  psecr: {}
  camera: {width_px: 256, fps: 112, noise_std: 0.0}
effects:
  - pressure: {cell_size_m: 0.01}
  - friction: {}
  - sensor_noise: {force_std_n: 0.5, torque_std_n_m: 0.01, psecr_std_n: 0.1}
