# Default graph: both feet's nodes, ROS 2 params format (usable with --ros-args --params-file).
# `shoe-floor graph --config config/graph.yaml`. The /shoe_floor_graph entry is read by the
# launcher only: `nodes` = "<type>:<fully qualified name>", `devices` = shoe-floor subcommands
# started first (device emulators). Each node's parameters follow, one entry per node.
/shoe_floor_graph:
  ros__parameters:
    nodes: ["alert_listener:/alert_listener"]
    devices: []

/alert_listener:
  ros__parameters:
    feet: ["left", "right"]
