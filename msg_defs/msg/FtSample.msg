# One decoded datagram of a 6-DOF force/torque sensor, with its timing evidence.
# header.stamp  = sample time on the host clock (device clock mapped by the online offset estimate)
# receive_stamp = host clock when the datagram was read from the socket
# wrench        = calibrated, tared wrench in the sensor frame (header.frame_id) [N, N m]
std_msgs/Header header
builtin_interfaces/Time receive_stamp
float64 device_time_s      # device clock, seconds (0 if the protocol carries none)
uint32 sequence            # unwrapped device sequence (low 32 bits)
uint32 status              # device status word (ATI RDT: 0 = healthy)
geometry_msgs/Wrench wrench
