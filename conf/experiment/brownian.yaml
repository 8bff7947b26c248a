# @package _global_
# Beyond the paper (Sec. 5: objects that "randomly rotate and oscillate"): Brownian beads of the
# paper's material at 300-700 um (conf/object/size/: stiffness ~ E D, reference force ~ E D^2)
# floating in water, agitated at the Stokes-Einstein rate D = k_B T / (6 pi eta R), grasped with
# the mean of their positions or the Kalman predictor. Metrics brownian.diffusion_measured_um2_s
# (from the recorded path before the first touch) against brownian.diffusion_model_um2_s, and the
# grasp (tracking.*). Each size calibrates its own VBFM line.
#   mvsim -m experiment=brownian
defaults:
  - override /medium: water
  - override /object/motion: brownian

label: brownian
stop_after: hold
hold:
  duration: 1.0
object:
  substrate_friction: 0.0
  tip_friction: 0.3
record:
  images: none

hydra:
  sweeper:
    params:
      +object/size: d300,d400,d500,d600,d700
      gripper_position.predictor: mean,kalman
