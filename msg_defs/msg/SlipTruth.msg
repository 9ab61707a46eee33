# Ground truth from the scene simulator (never published by the live graph).
std_msgs/Header header
string foot
bool in_contact
bool global_slip
float64 slip_fraction
float64 slip_velocity_x_m_s
float64 slip_velocity_y_m_s
float64 heel_displacement_m
float64 stance_percent
float64 available_cof
