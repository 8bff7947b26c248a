# @package _global_
# Issue 10: does the closed loop survive realistic images and actuators? Camera preset x actuator
# preset x blur x noise x start, a 2^(5-1) half fraction of resolution V (issue 25: every main effect
# and two-factor interaction still estimated), crossed with the gripper angle and two seeds: 96 full
# episodes of the full factorial's 192. The report gives the success rate and the paper's bounds per
# condition, and each factor's effect.
#   mvsim -m experiment=robustness
defaults:
  - override /task: episode
  - override /hydra/sweeper: design

label: robustness
hold:
  duration: 1.0
record:
  images: none

hydra:
  sweeper:
    fraction: [camera, actuator, camera.blur_sigma, camera.noise_std, +start]
    params:
      camera: ideal,microscope
      actuator: ideal,piezo
      camera.blur_sigma: 0,2        # px, on top of the lens
      camera.noise_std: 0,10        # grey levels (on the microscope: on top of its shot and read noise)
      gripper.angle: -0.2,0,0.2     # rad
      +start: paper,below
      seed: 0,1
