# Normal-load distribution f_n(x, y) = f_nx(x) f_ny(x, y) (seed 000 Sec. 3.1, Eqs. 1-2).
# header.frame_id = <foot>_contact; header.stamp = stamp of the PSECR/wrench sample it was made from.
uint8 FLAG_OK = 0
uint8 FLAG_NO_CONTACT = 1
uint8 FLAG_BAD_INPUT = 2       # NaN/Inf or inconsistent input: the field holds zeros, not numbers
uint8 FLAG_EDGE_OF_STANCE = 4  # first/last 5 % of stance: defined but less accurate
uint8 FLAG_UNDERDETERMINED = 8 # some section solved by minimum norm / regularisation

std_msgs/Header header
bool valid
uint8 flags
uint8 contour_source           # ContactContour.SOURCE_*
GridSpec grid
float64[] pressure_pa          # per cell, row-major (GridSpec)
uint8[] in_contact             # per cell, row-major: 1 inside the contact patch (the field's mask)
float64 total_force_n
float64 cop_x_m
float64 cop_y_m
float64 contact_length_m
# fitted longitudinal model (log-normal heel and toe terms)
float64 heel_scale_n
float64 toe_scale_n
float64 heel_mu                # log-normal location, ln(m)
float64 heel_sigma
float64 toe_mu
float64 toe_sigma
# lateral Legendre coefficients a_0..a_order per section, row-major (n_sections x (order+1))
uint8 legendre_order
float64[] section_x_m
float64[] legendre_coefficients
