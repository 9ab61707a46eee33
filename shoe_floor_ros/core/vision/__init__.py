"""Floor camera vision core (SFI Sec. 2): camera model, sole layout, renderer, contour, dots."""
