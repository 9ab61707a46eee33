# Painted-dot deformation / slip field seen by the floor camera (seed 000 Sec. 2, Figs. 10-11).
# header.frame_id = floor (camera floor plane, metric). header.stamp = exposure time.
uint8 DOT_STICK = 0
uint8 DOT_SLIP = 1
uint8 DOT_LOST = 2
uint8 DOT_OUTSIDE = 3          # dot outside the contact contour (not loaded)

std_msgs/Header header
bool valid
uint32[] dot_id                # index in the sole's dot layout
float64[] ref_x_m              # unloaded reference position [m]
float64[] ref_y_m
float64[] x_m                  # current position [m]
float64[] y_m
float64[] disp_x_m             # deformation = current - reference after removing rigid sole motion [m]
float64[] disp_y_m
uint8[] state                  # DOT_*
float64 slip_area_fraction     # slipping dots / dots in contact
uint32 landmarks_found
