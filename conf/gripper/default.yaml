# Two-jaw microgripper with a plunger. The gripper centre is on the gripper axis
# between the jaws at their base; the tips' centre lies `reach` ahead of it.
defaults:
  - schema
  - _self_
position: [0.0, 0.6e-3, 5.0e-3]  # m, gripper centre (paper Fig. 19)
angle: 0.0                # rad, in-plane rotation; held at 0 by default
jaw_gap: 0.5e-3           # m, jaw inner face to the axis (gap jaw to centre)
plunger_position: 0.0     # m, 0 = retracted
reach: 4.0e-3             # m, gripper centre -> tips' centre: tips start at x = 3.9-4.1 mm, inside the view
jaw_width: 40.0e-6        # m
tip_length: 200.0e-6      # m
jaw_length: 3.8e-3        # m
thickness: 0.34e-3        # m; the camera sees the top face at z = 5.17 mm
plunger_width: 0.2e-3     # m
plunger_length: 3.0e-3    # m
plunger_setback: 0.6e-3   # m
plunger_stroke: 1.2e-3    # m
max_jaw_gap: 0.6e-3       # m
friction: 0.3
# Piezo XY stage: 5 mm/s, 5 ms lag; piezo jaws and plunger: 1.5-2 mm/s, 2 ms lag.
stage: {max_velocity: 5.0e-3, time_constant: 5.0e-3}   # m/s, s
rotation: {max_velocity: 0.5, time_constant: 5.0e-3}   # rad/s, s
jaws: {max_velocity: 1.5e-3, time_constant: 2.0e-3}    # m/s per jaw, s
plunger: {max_velocity: 2.0e-3, time_constant: 2.0e-3} # m/s, s
