"""Floor camera vision core (seed 000 Sec. 2): camera model, sole layout, renderer, contour, dots."""
