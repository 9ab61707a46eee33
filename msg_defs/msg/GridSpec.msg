# Regular 2-D grid laid in the frame of the enclosing message's header (REP 103, SI).
# Cell (ix, iy) has its centre at (origin_x_m + (ix + 0.5) * cell_size_m,
# origin_y_m + (iy + 0.5) * cell_size_m). Per-cell arrays are row-major: index = iy * nx + ix.
float64 origin_x_m
float64 origin_y_m
float64 cell_size_m
uint32 nx
uint32 ny
