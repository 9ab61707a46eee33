# Default graph: both feet's nodes, ROS 2 params format (usable with --ros-args --params-file).
# `shoe-floor graph --config config/graph.yaml`. The /shoe_floor_graph entry is read by the
# launcher only: `nodes` = "<type>:<fully qualified name>", `devices` = shoe-floor subcommands
# started first (device emulators). Node parameters follow, each written once: "/*/<node>" (rcl
# wildcard: one namespace token) holds what both feet share, "/left/<node>" / "/right/<node>"
# after it only what differs (ports, per-unit calibration); a later, exact entry wins, for the
# live nodes (rcl) and offline (shoe_floor_ros.config.node_params) alike.
/shoe_floor_graph:
  ros__parameters:
    nodes: ["alert_listener:/alert_listener",
            "rcof_monitor:/left/rcof_monitor", "rcof_monitor:/right/rcof_monitor",
            "pressure_estimator:/left/pressure_estimator",
            "pressure_estimator:/right/pressure_estimator",
            "slip_predictor:/left/slip_predictor", "slip_predictor:/right/slip_predictor",
            "ft_driver:/left/ft_driver", "ft_driver:/right/ft_driver",
            "psecr_reader:/left/psecr_reader", "psecr_reader:/right/psecr_reader"]
    devices: []

/alert_listener:
  ros__parameters:
    feet: ["left", "right"]

# RCOF monitor (docs/rcof.md): forces in N, times in s. Gate in N, or a fraction of body weight
# when gate_body_weight_fraction and body_weight_n are both > 0. Events: heel strike / toe-off =
# crossings of contact_threshold_n; a contact must reach confirm_threshold_n (hysteresis).
# Filters off by default (raw RCOF as in the literature definition); 0 = off.
/*/rcof_monitor:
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
    unloading_fraction: 0.3       # no alert once F_z < this x the stance peak (toe-off)
    online_cutoff_hz: 0.0
    offline_cutoff_hz: 0.0
    filter_order: 2

# Pressure estimator (docs/pressure.md): log-normal x Legendre normal load of seed 000 Sec. 3.1.
# Grid cell in m; sigma = log-normal shape (Table 1's 0.4 read as sigma); tie_peaks = the paper's
# mu_H + mu_T = l_s; sync window/age in s. Without a vision contour the sole outline (m) clipped by
# the stance phase is used.
/*/pressure_estimator:
  ros__parameters:
    use_vision_contour: true
    estimator:
      cell_size_m: 0.005
      legendre_order: 5
      section_interpolation: "linear"
      legendre_regularisation: 1.0e-4
      tie_peaks: false
      fit_sigma: true
      sigma_mode: "frame"          # or "stance": fitted on the first frames, then held (paper)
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
/*/slip_predictor:
  ros__parameters:
    mode: "stateful"
    mu_static: 1.05
    mu_dynamic: 0.75
    spring_scale: 1.0
    beam_cell_size_m: 0.0
    min_normal_force_n: 20.0
    rcof_gate_n: 50.0
    unloading_fraction: 0.3       # no new warning / onset once F_z < this x the stance peak
    fused: true                   # also run the fused wrench detector (SlipAlert SOURCE_FUSED; docs/validation.md)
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
      partial_on_fraction: 0.3
      partial_off_fraction: 0.15
      termination_stick_fraction: 0.25
      debounce_samples: 2
      decision: "model"
      fraction_basis: "load"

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

# F/T driver (docs/protocols.md, core/ft/driver.py FtDriverConfig): one node per foot, both
# sensors. protocol "shoe" = the shoe's wireless module sends both sensors to listen_port (sensor_id
# 0 = hindfoot, 1 = forefoot; total wrench paired by the shared trigger sequence); protocol "rdt" =
# one ATI Net F/T box per sensor at device_host:device_port (real boxes: port 49152 each, its own
# IP), pairing "stamp". Sensor pose in shoe_<foot>: position_m (x forward from the heel tip, z up
# from the sole bottom), rpy_rad. wrench = (calibration_matrix @ raw) / counts_per_force|torque.
# Emulators must invert the same calibration: `shoe-floor emulate ft --params-file config/graph.yaml`.
/*/ft_driver:
  ros__parameters:
    protocol: "shoe"
    bind_host: "127.0.0.1"
    allowed_sources: ["127.0.0.1"]
    pairing: "sequence"
    pair_tolerance_s: 0.004
    stale_timeout_s: 0.05
    tare_samples: 100
    tare_timeout_s: 5.0
    keepalive_s: 0.25
    max_abs_force_n: 20000.0
    max_abs_torque_nm: 2000.0
    diagnostics_period_s: 0.5
    reader_rt_priority: 10
    hindfoot:
      enabled: true
      sensor_id: 0
      device_host: "127.0.0.1"
      rate_hz: 100.0
      position_m: [0.05, 0.0, 0.017]
      rpy_rad: [0.0, 0.0, 0.0]
      calibration_matrix: [0.9724, 0.0180, -0.0142, 0.0179, -0.0075, -0.0031,
                           0.0131, 1.0017, 0.0020, -0.0189, 0.0101, 0.0015,
                           -0.0068, 0.0115, 0.9976, -0.0019, -0.0146, -0.0039,
                           -0.0119, -0.0095, 0.0100, 0.9737, -0.0006, 0.0192,
                           0.0185, 0.0090, 0.0016, -0.0089, 1.0085, 0.0188,
                           0.0006, -0.0154, 0.0049, 0.0111, 0.0045, 1.0212]
      counts_per_force: 1000.0
      counts_per_torque: 50000.0
    forefoot:
      enabled: true
      sensor_id: 1
      device_host: "127.0.0.1"
      rate_hz: 100.0
      position_m: [0.19, 0.0, 0.012]
      rpy_rad: [0.0, 0.0, 0.0]
      calibration_matrix: [1.0010, -0.0081, 0.0126, -0.0163, 0.0040, 0.0091,
                           -0.0125, 1.0056, -0.0090, 0.0063, 0.0025, -0.0140,
                           -0.0027, 0.0068, 1.0217, 0.0053, 0.0187, 0.0073,
                           -0.0043, -0.0125, -0.0062, 0.9963, 0.0156, 0.0110,
                           -0.0073, 0.0170, -0.0012, 0.0078, 1.0235, -0.0158,
                           -0.0119, 0.0154, 0.0072, 0.0140, 0.0058, 1.0068]
      counts_per_force: 1000.0
      counts_per_torque: 50000.0

/left/ft_driver:
  ros__parameters:
    foot: "left"
    listen_port: 50100
    hindfoot:
      device_port: 49152
    forefoot:
      device_port: 49153

/right/ft_driver:
  ros__parameters:
    foot: "right"
    listen_port: 50110
    hindfoot:
      device_port: 49162
    forefoot:
      device_port: 49163

# PSECR reader (docs/protocols.md, core/psecr/reader.py PsecrReaderConfig): 32 units; layout_file
# (x, y, section of the left sole; the right one mirrors y; "" = the same built-in layout); force =
# unit_gain * interp(raw - unit_offset_raw; curve_raw, curve_force_n); raw >= saturation_raw is
# saturated, raw <= dead_raw_max (open circuit) or a unit in dead_units (-1 = none) is dead.
/*/psecr_reader:
  ros__parameters:
    bind_host: "127.0.0.1"
    allowed_sources: ["127.0.0.1"]
    n_units: 32
    layout_file: "config/psecr_layout.yaml"
    curve_raw: [0.0, 250.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0, 3500.0, 3900.0]
    curve_force_n: [0.0, 1.298, 3.672, 10.387, 19.082, 29.379, 41.059, 53.973, 68.014, 80.0]
    saturation_raw: 4000.0
    dead_raw_max: 5.0
    dead_units: [-1]
    stale_timeout_s: 0.05
    diagnostics_period_s: 0.5

/left/psecr_reader:
  ros__parameters:
    foot: "left"
    listen_port: 50200
    unit_gain: [0.941, 1.0, 1.016, 0.925, 0.944, 1.069, 0.931, 0.941, 1.072, 1.02, 0.979, 1.002, 1.026, 0.964, 0.942, 1.046,
                1.027, 1.002, 1.051, 1.008, 1.077, 0.953, 1.009, 0.997, 0.977, 1.015, 0.958, 1.048, 1.059, 0.941, 0.995, 0.964]
    unit_offset_raw: [83.0, 116.0, 97.0, 86.0, 107.0, 88.0, 116.0, 88.0, 81.0, 88.0, 94.0, 99.0, 117.0, 108.0, 93.0, 80.0,
                      86.0, 120.0, 98.0, 108.0, 82.0, 81.0, 114.0, 104.0, 92.0, 93.0, 83.0, 87.0, 81.0, 114.0, 99.0, 85.0]

/right/psecr_reader:
  ros__parameters:
    foot: "right"
    listen_port: 50210
    unit_gain: [0.96, 1.071, 0.95, 0.949, 0.976, 0.957, 1.027, 0.938, 1.063, 1.057, 0.92, 1.007, 0.937, 0.961, 0.987, 0.993,
                0.995, 1.068, 0.961, 0.95, 1.027, 1.071, 1.068, 1.061, 0.93, 1.07, 1.024, 1.059, 0.985, 0.955, 1.047, 1.026]
    unit_offset_raw: [111.0, 88.0, 85.0, 111.0, 80.0, 118.0, 85.0, 104.0, 97.0, 93.0, 86.0, 111.0, 117.0, 109.0, 104.0, 109.0,
                      101.0, 102.0, 117.0, 91.0, 89.0, 118.0, 118.0, 99.0, 112.0, 110.0, 118.0, 83.0, 116.0, 100.0, 98.0, 108.0]
