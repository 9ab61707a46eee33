# 32 PSECR units of the left sole in shoe_left (x forward from the heel tip, y left) [m];
# section = transverse section index (seed 000 Sec. 3.1). The right sole mirrors y.
# Generated from shoe_floor_ros.core.psecr.layout.default_layout().
sole_length_m: 0.26
units:
- {x_m: 0.02, y_m: -0.012, section: 0}
- {x_m: 0.02, y_m: 0.012, section: 0}
- {x_m: 0.04, y_m: -0.02, section: 1}
- {x_m: 0.04, y_m: 0.0, section: 1}
- {x_m: 0.04, y_m: 0.02, section: 1}
- {x_m: 0.06, y_m: -0.022, section: 2}
- {x_m: 0.06, y_m: 0.0, section: 2}
- {x_m: 0.06, y_m: 0.022, section: 2}
- {x_m: 0.08, y_m: -0.022, section: 3}
- {x_m: 0.08, y_m: 0.0, section: 3}
- {x_m: 0.08, y_m: 0.022, section: 3}
- {x_m: 0.1, y_m: 0.02, section: 4}
- {x_m: 0.12, y_m: 0.024, section: 5}
- {x_m: 0.14, y_m: 0.01, section: 6}
- {x_m: 0.14, y_m: 0.03, section: 6}
- {x_m: 0.165, y_m: -0.036, section: 7}
- {x_m: 0.165, y_m: -0.012, section: 7}
- {x_m: 0.165, y_m: 0.012, section: 7}
- {x_m: 0.165, y_m: 0.034, section: 7}
- {x_m: 0.19, y_m: -0.04, section: 8}
- {x_m: 0.19, y_m: -0.014, section: 8}
- {x_m: 0.19, y_m: 0.012, section: 8}
- {x_m: 0.19, y_m: 0.036, section: 8}
- {x_m: 0.212, y_m: -0.04, section: 9}
- {x_m: 0.212, y_m: -0.015, section: 9}
- {x_m: 0.212, y_m: 0.01, section: 9}
- {x_m: 0.212, y_m: 0.032, section: 9}
- {x_m: 0.235, y_m: -0.03, section: 10}
- {x_m: 0.235, y_m: -0.005, section: 10}
- {x_m: 0.235, y_m: 0.018, section: 10}
- {x_m: 0.252, y_m: -0.022, section: 11}
- {x_m: 0.252, y_m: 0.0, section: 11}
