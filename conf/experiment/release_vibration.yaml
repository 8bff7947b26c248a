# @package _global_
# Beyond the paper (Sec. 6: "released at an accurate position ... without damage"): the vibrating
# release at each frequency. The jaws open while vibrating 1 um; a tip's bond lets go once the force
# that makes the object follow the vibration, A w sqrt((m w)^2 + c^2) (mvsim.sim.softobject.
# vibration_force), reaches its pull-off: about 3 kHz for the paper's 500 um object (65 ng, 23.6 uN).
# Below, a tip drags the object off the place. Metrics pick_place.placement_error_um, release.drag_um.
#   mvsim -m experiment=release_vibration
defaults:
  - override /task: pick_place

label: release_vibration
object:
  tip_friction: 0.3
release:
  method: vibration
  vibration_amplitude: 1.0e-6
record:
  images: none

hydra:
  sweeper:
    params:
      release.vibration_frequency: 1.5e3,2.5e3,2.8e3,3.4e3,5e3,1e4
