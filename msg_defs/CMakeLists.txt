cmake_minimum_required(VERSION 3.8)
project(shoe_floor_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

set(msg_files
  "msg/GridSpec.msg"
  "msg/PsecrReadings.msg"
  "msg/FtSample.msg"
  "msg/ContactContour.msg"
  "msg/DotField.msg"
  "msg/PressureField.msg"
  "msg/FrictionField.msg"
  "msg/SlipAlert.msg"
  "msg/RcofState.msg"
  "msg/GaitEvent.msg"
  "msg/StepSummary.msg"
  "msg/SlipTruth.msg"
  "msg/FloorCondition.msg"
)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
