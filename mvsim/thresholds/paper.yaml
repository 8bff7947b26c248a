# The paper's new-generation results (Tables 1, 3, 4) as bounds on an episode's metrics.json.
#   mvsim-check RUN_OR_SWEEP_DIR --thresholds paper   (or the path of this file)
# A bound applies to every run that has the metric; runs without it (other tasks) skip it.
completed: {equals: true}
gripper_position.settling_time_x_s: {max: 0.5}
gripper_position.settling_time_y_s: {max: 0.5}
gripper_position.steady_state_error_x_px: {max: 0.5}
gripper_position.steady_state_error_y_px: {max: 0.5}
gripper_position.overshoot_x_px: {max: 0.5}
gripper_position.overshoot_y_px: {max: 0.5}
# The paper reports 0 uN. A contact seen in the images comes with the force of the last period's
# closing: mvsim measures 0.7-1.5 uN at 10-40 Hz (README), so the gate is 2 uN, not 0.
jaw_position.max_contact_force_uN: {max: 2}
jaw_position.length_measurements: {equals: 1}
# The paper prints 1.56 uN (3 figures): values that round to it pass; a slope calibrated under noise moves it by 0.1 %.
force_control.force_resolution_uN: {max: 1.565}
force_control.max_force_error_uN: {max: 4}
force_control.settling_time_s: {max: 1.5}
force_control.steady_state_error_pct: {max: 1.2}
release.detached: {equals: true}
