# Friction and slip distribution from the beam-spring network (seed 000 Sec. 3.2, Algorithm 1).
# header.frame_id = <foot>_contact; header.stamp = stamp of the input sample.
std_msgs/Header header
bool valid
GridSpec grid
uint8[] in_contact             # per cell: 1 where a beam exists
float64[] friction_x_n         # contact friction f_f per beam [N]
float64[] friction_y_n
float64[] deflection_x_m       # beam tip deflection delta [m]
float64[] deflection_y_m
uint8[] stick                  # 1 stick, 0 slip (per cell; 0 outside contact)
float64 slip_fraction          # slipping beams / beams
bool global_slip
float64 applied_friction_x_n   # total friction demand F_f
float64 applied_friction_y_n
float64 capacity_n             # mu * sum f_z
float64 mu                     # coefficient in force this frame (static or dynamic)
uint32 iterations
float64 residual_n             # force-balance residual at exit
uint32 beam_count
