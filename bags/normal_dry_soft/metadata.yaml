rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  relative_file_paths:
  - normal_dry_soft_0.mcap
  duration:
    nanoseconds: 1900000000
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  message_count: 1212
  topics_with_message_count:
  - topic_metadata:
      name: /left/ft/forefoot/wrench
      type: geometry_msgs/msg/WrenchStamped
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
    message_count: 191
  - topic_metadata:
      name: /left/ft/hindfoot/wrench
      type: geometry_msgs/msg/WrenchStamped
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
    message_count: 191
  - topic_metadata:
      name: /left/ft/total_wrench
      type: geometry_msgs/msg/WrenchStamped
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
    message_count: 191
  - topic_metadata:
      name: /left/psecr/readings
      type: shoe_floor_msgs/msg/PsecrReadings
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_1ecf61f80ced8d6faa0d3cbae5695cd50051c44bfaeacc94756faf7cbd6f22d8
    message_count: 191
  - topic_metadata:
      name: /left/truth/slip
      type: shoe_floor_msgs/msg/SlipTruth
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_016780d9261a337b688714ee7966636f29423d7c8125bd28f95a341c256f611f
    message_count: 191
  - topic_metadata:
      name: /left/truth/pressure
      type: shoe_floor_msgs/msg/PressureField
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_d4ad94f6a3dbf79d654ecc661344452f39efeed0078dafdb82976352f7937e3b
    message_count: 129
  - topic_metadata:
      name: /left/truth/friction
      type: shoe_floor_msgs/msg/FrictionField
      serialization_format: cdr
      offered_qos_profiles: []
      type_description_hash: RIHS01_648557f050416f95cc0e01a32e3e03272aaae2d1940b7990bc1cc67da4f0dee1
    message_count: 128
  compression_format: ''
  compression_mode: ''
  files:
  - path: normal_dry_soft_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000000000000
    duration:
      nanoseconds: 1900000000
    message_count: 1212
  custom_data: null
  ros_distro: jazzy
