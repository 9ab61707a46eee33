rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  relative_file_paths:
  - worn_sole_dry_0.mcap
  duration:
    nanoseconds: 850000000
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  message_count: 485
  topics_with_message_count:
  - topic_metadata:
      name: /left/ft/forefoot/wrench
      type: geometry_msgs/msg/WrenchStamped
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
    message_count: 84
  - topic_metadata:
      name: /left/ft/hindfoot/wrench
      type: geometry_msgs/msg/WrenchStamped
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
    message_count: 85
  - topic_metadata:
      name: /left/ft/total_wrench
      type: geometry_msgs/msg/WrenchStamped
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
    message_count: 83
  - topic_metadata:
      name: /left/psecr/readings
      type: shoe_floor_msgs/msg/PsecrReadings
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_1ecf61f80ced8d6faa0d3cbae5695cd50051c44bfaeacc94756faf7cbd6f22d8
    message_count: 83
  - topic_metadata:
      name: /left/truth/slip
      type: shoe_floor_msgs/msg/SlipTruth
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_016780d9261a337b688714ee7966636f29423d7c8125bd28f95a341c256f611f
    message_count: 86
  - topic_metadata:
      name: /left/truth/pressure
      type: shoe_floor_msgs/msg/PressureField
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_d4ad94f6a3dbf79d654ecc661344452f39efeed0078dafdb82976352f7937e3b
    message_count: 64
  compression_format: ''
  compression_mode: ''
  files:
  - path: worn_sole_dry_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000000000000
    duration:
      nanoseconds: 850000000
    message_count: 485
  custom_data: null
  ros_distro: jazzy
