# One frame of the 32-unit PSECR (pressure-sensitive electro-conductive rubber) array in the sole.
# Seed 000 Sec. 2. header.stamp = sample time on the host clock; header.frame_id = shoe frame.
uint8 STATUS_OK = 0
uint8 STATUS_SATURATED = 1
uint8 STATUS_DEAD = 2
uint8 STATUS_INVALID = 4

std_msgs/Header header
builtin_interfaces/Time receive_stamp   # host time the frame arrived
uint32 sequence
float64[] force_n          # calibrated normal force per unit [N]; 0 where status != OK
float64[] raw              # raw reading per unit (device counts)
uint8[] status             # bit flags per unit (STATUS_*)
float64[] unit_x_m         # unit position in the shoe frame [m]
float64[] unit_y_m
uint16[] section_index     # transverse section each unit belongs to
