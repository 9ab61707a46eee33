# Default graph: both feet's nodes, ROS 2 params format (usable with --ros-args --params-file).
# `shoe-floor graph --config config/graph.yaml`. The /shoe_floor_graph entry is read by the
# launcher only: `nodes` = "<type>:<fully qualified name>", `devices` = shoe-floor subcommands
# started first (device emulators). Each node's parameters follow, one entry per node.
/shoe_floor_graph:
  ros__parameters:
    nodes: ["alert_listener:/alert_listener",
            "rcof_monitor:/left/rcof_monitor", "rcof_monitor:/right/rcof_monitor",
            "pressure_estimator:/left/pressure_estimator",
            "pressure_estimator:/right/pressure_estimator",
            "slip_predictor:/left/slip_predictor", "slip_predictor:/right/slip_predictor"]
    devices: []

/alert_listener:
  ros__parameters:
    feet: ["left", "right"]

# RCOF monitor (docs/rcof.md): forces in N, times in s. Gate in N, or a fraction of body weight
# when gate_body_weight_fraction and body_weight_n are both > 0. Events: heel strike / toe-off =
# crossings of contact_threshold_n; a contact must reach confirm_threshold_n (hysteresis).
# Filters off by default (raw RCOF as in the literature definition); 0 = off.
/left/rcof_monitor:
  ros__parameters:
    gate_n: 50.0
    gate_body_weight_fraction: 0.0
    body_weight_n: 0.0
    contact_threshold_n: 20.0
    confirm_threshold_n: 50.0
    min_swing_s: 0.02
    min_stance_s: 0.10
    max_gap_s: 0.05
    saturation_n: 0.0
    weight_acceptance_fraction: 0.30
    available_cof: 0.88
    alert_rearm_fraction: 0.9
    online_cutoff_hz: 0.0
    offline_cutoff_hz: 0.0
    filter_order: 2

/right/rcof_monitor:
  ros__parameters:
    gate_n: 50.0
    gate_body_weight_fraction: 0.0
    body_weight_n: 0.0
    contact_threshold_n: 20.0
    confirm_threshold_n: 50.0
    min_swing_s: 0.02
    min_stance_s: 0.10
    max_gap_s: 0.05
    saturation_n: 0.0
    weight_acceptance_fraction: 0.30
    available_cof: 0.88
    alert_rearm_fraction: 0.9
    online_cutoff_hz: 0.0
    offline_cutoff_hz: 0.0
    filter_order: 2

# Pressure estimator (docs/pressure.md): log-normal x Legendre normal load of seed 000 Sec. 3.1.
# Grid cell in m; sigma = log-normal shape (Table 1's 0.4 read as sigma); tie_peaks = the paper's
# mu_H + mu_T = l_s; sync window/age in s. Without a vision contour the sole outline (m) clipped by
# the stance phase is used.
/left/pressure_estimator:
  ros__parameters:
    use_vision_contour: true
    estimator:
      cell_size_m: 0.005
      legendre_order: 5
      section_interpolation: "linear"
      legendre_regularisation: 1.0e-4
      tie_peaks: false
      fit_sigma: true
      sigma_default: 0.4
      min_total_force_n: 20.0
      edge_of_stance_fraction: 0.05
    sync:
      window_s: 0.004
      max_pending: 20
      contour_max_age_s: 0.05
    outline:
      length_m: 0.27
      heel_width_m: 0.065
      ball_width_m: 0.095
      flat_foot_from: 0.25
      heel_off_from: 0.6
    stance:
      heel_strike_n: 50.0
      toe_off_n: 30.0
      default_stance_s: 0.65

/right/pressure_estimator:
  ros__parameters:
    use_vision_contour: true
    estimator:
      cell_size_m: 0.005
      legendre_order: 5
      section_interpolation: "linear"
      legendre_regularisation: 1.0e-4
      tie_peaks: false
      fit_sigma: true
      sigma_default: 0.4
      min_total_force_n: 20.0
      edge_of_stance_fraction: 0.05
    sync:
      window_s: 0.004
      max_pending: 20
      contour_max_age_s: 0.05
    outline:
      length_m: 0.27
      heel_width_m: 0.065
      ball_width_m: 0.095
      flat_foot_from: 0.25
      heel_off_from: 0.6
    stance:
      heel_strike_n: 50.0
      toe_off_n: 30.0
      default_stance_s: 0.65

# Slip predictor (docs/friction.md): beam-spring network of seed 000 Sec. 3.2. mu_* = available
# COF (seed 000 Table 1: dry 1.05 / 0.75; soap scenes use 0.1); sole = hard 70A 5 mm (soft:
# 30A, 10 mm); beam_cell_size_m 0 = one beam per pressure cell. Alerts: partial slip when the
# slip fraction passes partial_on_fraction (re-armed below partial_off_fraction), onset at
# global slip, termination when stick fraction >= termination_stick_fraction; debounced.
/left/slip_predictor:
  ros__parameters:
    mode: "stateful"
    mu_static: 1.05
    mu_dynamic: 0.75
    spring_scale: 1.0
    beam_cell_size_m: 0.0
    min_normal_force_n: 20.0
    rcof_gate_n: 50.0
    sole:
      shore_a: 70.0
      thickness_m: 0.005
      youngs_pa: 0.0
    solver:
      relaxation: 1.3
      tolerance_n: 1.0e-5
      tolerance_rel: 1.0e-4
      max_iterations: 300
      ramp_step_n: 5.0
      substeps: 1
      collective: true
    alerts:
      partial_on_fraction: 0.6
      partial_off_fraction: 0.45
      termination_stick_fraction: 0.25
      debounce_samples: 2
      decision: "model"

/right/slip_predictor:
  ros__parameters:
    mode: "stateful"
    mu_static: 1.05
    mu_dynamic: 0.75
    spring_scale: 1.0
    beam_cell_size_m: 0.0
    min_normal_force_n: 20.0
    rcof_gate_n: 50.0
    sole:
      shore_a: 70.0
      thickness_m: 0.005
      youngs_pa: 0.0
    solver:
      relaxation: 1.3
      tolerance_n: 1.0e-5
      tolerance_rel: 1.0e-4
      max_iterations: 300
      ramp_step_n: 5.0
      substeps: 1
      collective: true
    alerts:
      partial_on_fraction: 0.6
      partial_off_fraction: 0.45
      termination_stick_fraction: 0.25
      debounce_samples: 2
      decision: "model"

# Floor camera (optional, not started by default; docs/vision.md): the full camera graph with
# every parameter is config/graph_camera.yaml. To run it inside this graph, add
# "camera_source:/camera_source" and "contour_extractor:/left/contour_extractor" to nodes.
/camera_source:
  ros__parameters:
    source: "synthetic"
    rate_hz: 112.0

/left/contour_extractor:
  ros__parameters:
    foot: "left"
    markers_rate_hz: 15.0
