# Heel strike / toe-off detected from the vertical force with hysteresis.
# header.stamp = time of the event (threshold crossing, interpolated), host clock.
uint8 HEEL_STRIKE = 1
uint8 TOE_OFF = 2

std_msgs/Header header
uint8 type
string foot
float64 normal_force_n
uint32 step_index
