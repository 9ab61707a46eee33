# Required coefficient of friction of the total wrench (seed 000 Sec. 1, 4; seed 001).
# header.stamp = sample time of the wrench it was computed from.
uint8 PHASE_SWING = 0
uint8 PHASE_STANCE = 1

std_msgs/Header header
bool valid                     # false outside the normal-force gate: rcof is then 0, not a number
float64 rcof
float64 normal_force_n
float64 shear_force_n
float64 stance_percent         # online estimate, 0..100 (valid only in stance)
uint8 gait_phase
