rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    floor_mu_kinetic: '0.75'
    floor_mu_static: '1.05'
    floor_name: dry
  duration:
    nanoseconds: 1900000000
  files:
  - duration:
      nanoseconds: 1900000000
    message_count: 1213
    path: normal_dry_hard.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000000000000
  message_count: 1213
  relative_file_paths:
  - normal_dry_hard.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 1
    topic_metadata:
      name: /floor/condition
      offered_qos_profiles: []
      serialization_format: cdr
      type: shoe_floor_msgs/msg/FloorCondition
      type_description_hash: 
        RIHS01_697d080928e78cb7f694d98eceb7bd546840006de6390121d6840f9aa432c330
  - message_count: 191
    topic_metadata:
      name: /left/ft/forefoot/wrench
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/WrenchStamped
      type_description_hash: 
        RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
  - message_count: 191
    topic_metadata:
      name: /left/ft/hindfoot/wrench
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/WrenchStamped
      type_description_hash: 
        RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
  - message_count: 191
    topic_metadata:
      name: /left/ft/total_wrench
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/WrenchStamped
      type_description_hash: 
        RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77
  - message_count: 191
    topic_metadata:
      name: /left/psecr/readings
      offered_qos_profiles: []
      serialization_format: cdr
      type: shoe_floor_msgs/msg/PsecrReadings
      type_description_hash: 
        RIHS01_1ecf61f80ced8d6faa0d3cbae5695cd50051c44bfaeacc94756faf7cbd6f22d8
  - message_count: 191
    topic_metadata:
      name: /left/truth/slip
      offered_qos_profiles: []
      serialization_format: cdr
      type: shoe_floor_msgs/msg/SlipTruth
      type_description_hash: 
        RIHS01_016780d9261a337b688714ee7966636f29423d7c8125bd28f95a341c256f611f
  - message_count: 129
    topic_metadata:
      name: /left/truth/pressure
      offered_qos_profiles: []
      serialization_format: cdr
      type: shoe_floor_msgs/msg/PressureField
      type_description_hash: 
        RIHS01_d4ad94f6a3dbf79d654ecc661344452f39efeed0078dafdb82976352f7937e3b
  - message_count: 128
    topic_metadata:
      name: /left/truth/friction
      offered_qos_profiles: []
      serialization_format: cdr
      type: shoe_floor_msgs/msg/FrictionField
      type_description_hash: 
        RIHS01_648557f050416f95cc0e01a32e3e03272aaae2d1940b7990bc1cc67da4f0dee1
  version: 9
