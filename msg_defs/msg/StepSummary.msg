# Summary of one stance phase, published at toe-off.
std_msgs/Header header
string foot
uint32 step_index
builtin_interfaces/Time heel_strike
builtin_interfaces/Time toe_off
float64 stance_duration_s
float64 peak_rcof_weight_acceptance
float64 peak_rcof_weight_acceptance_time_s   # from heel strike
float64 peak_rcof_stance
float64 peak_rcof_stance_time_s
float64 available_cof
float64 margin                  # available_cof - peak_rcof_stance
float64 slip_probability        # 0..1, model documented in docs/
bool partial                    # stance touched a recording boundary or a gap
