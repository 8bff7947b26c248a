# @package gripper
# Piezo actuators (issue 10): a piezo XY flexure stage and a piezo microgripper's jaws, each driven
# by the integral of its commanded velocity (saturated at max_velocity), through Bouc-Wen
# hysteresis, creep and a lightly damped resonance (mvsim/sim/actuators.py; the sources, and which
# values are representative, in mvsim/schema/gripper.py). The jaws run open loop; the stage in closed loop
# on its own sensors, which removes its hysteresis and creep and leaves its resonance. Rotation
# and plunger stay ideal velocity sources.
#   mvsim actuator=piezo
# The jaws' creep slows every force controller preset tuned on the ideal plant (0.6-1.3 s to settle at
# 30 Hz instead of 0.13-0.17 s): controller/force=improved_pid_piezo is tuned for these jaws.
stage:
  model: piezo
  piezo:
    stroke: 2.0e-3            # m, drive limit either side of the start; the gripper travels ~1.2 mm in x
    gain: 1.0                 # d, m of displacement per m of drive
    natural_frequency: 150.0  # Hz, a long-travel flexure stage with the gripper on it
    damping_ratio: 0.05
    hysteresis:               # open loop: alpha 0.35, a loop over the whole stroke 13 % of its output wide
      alpha: 0.0
      beta: 600.0             # 1/m
      gamma: 600.0            # 1/m
    creep:                    # open loop: factor 0.015, 1.5 % of a drive change per time decade
      factor: 0.0
      time_constants: [0.1, 1.0, 10.0, 100.0]  # s
rotation: {model: ideal}
jaws:
  model: piezo
  piezo:
    stroke: 400.0e-6          # m per jaw; closing on the object takes ~340 um of drive
    gain: 1.0
    natural_frequency: 800.0  # Hz, a piezo bender with its tip
    damping_ratio: 0.1
    hysteresis:               # a loop over the whole stroke is 16 % of its output wide
      alpha: 0.4
      beta: 2250.0            # 1/m
      gamma: 2250.0           # 1/m
    creep:                    # 1.5 % of a drive change per time decade, 0.1 s to ~300 s
      factor: 0.015
      time_constants: [0.1, 1.0, 10.0, 100.0]  # s
plunger: {model: ideal}
