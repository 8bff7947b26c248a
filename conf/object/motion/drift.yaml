# The medium moves at a constant velocity in the image plane; a floating object (no substrate
# friction) drifts with it at 30 um/s along -x, towards the gripper's tips.
#   mvsim medium=water object/motion=drift [object.motion.velocity=[-3e-5,0]]
defaults:
  - schema
  - _self_
model: drift
velocity: [-3.0e-5, 0.0]   # m/s, world (x, y)
thermal: false
