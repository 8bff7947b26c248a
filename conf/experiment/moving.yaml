# @package _global_
# Beyond the paper (Sec. 5-6: objects that "flow at speed, such as cells in blood vessels"): a
# floating object carried along the channel's centre line towards +x (away from the tips) at each
# speed, grasped with the mean of its positions (the paper's assumption: it lies still) or a
# constant-velocity Kalman predictor whose velocity the stage follows until the jaws touch; the
# jaws' faces' friction (0.3) holds it. Metrics tracking.grasped, following_error_rms_um,
# first_touch_force_uN. With camera_control.tracking the camera moves with the tips and the object
# while the stage aligns, then with the followed object. The release is by vibration: the paper's
# plunger pushes a floating object along with the tip it sticks to (nothing holds it to the
# substrate). The paper's VBFM line (the automatic calibration squeezes the object as it is: moving, here).
#   mvsim -m experiment=moving
defaults:
  - override /medium: water
  - override /object/motion: flow

label: moving
release:
  method: vibration
vbfm:
  calibration: paper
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
      object.motion.max_velocity: 1.0e-5,1.0e-4,3.0e-4,1.0e-3
      gripper_position.predictor: mean,kalman
      camera_control.tracking: false,true
