# Contact contour of the sole on the floor (seed 000 Sec. 3.1, contact frame B).
# header.frame_id = <foot>_contact: origin at rear tip C1, x forward through front tip C2, y left.
uint8 SOURCE_VISION = 0          # laser contour from the camera
uint8 SOURCE_STANCE_MODEL = 1    # configured sole outline clipped by the stance phase
uint8 SOURCE_NONE = 2

std_msgs/Header header
uint8 source
bool valid                     # false: no contact, or the frame could not be measured
float64[] x_m                  # closed polygon vertices (counter-clockwise, not repeated) [m]
float64[] y_m
float64 area_m2
float64 length_m               # l_s, C1 to C2 [m]
# pose of the contact frame in the shoe frame (planar) [m, rad]
float64 origin_in_shoe_x_m
float64 origin_in_shoe_y_m
float64 heading_in_shoe_rad
