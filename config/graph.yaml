# Default graph: both feet's nodes, ROS 2 params format (usable with --ros-args --params-file).
# `shoe-floor graph --config config/graph.yaml`. The /shoe_floor_graph entry is read by the
# launcher only: `nodes` = "<type>:<fully qualified name>", `devices` = shoe-floor subcommands
# started first (device emulators). Each node's parameters follow, one entry per node.
/shoe_floor_graph:
  ros__parameters:
    nodes: ["alert_listener:/alert_listener",
            "rcof_monitor:/left/rcof_monitor", "rcof_monitor:/right/rcof_monitor"]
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
