# @package _global_
# Beyond the paper (Sec. 6: "grasped with an accurate position and force control and then released
# to another position", "at an accurate position and attitude"): pick the object, carry it 180 um
# through the camera to place.position turning it 0.2 rad (place.angle) with the force loop closed,
# release it; at each sample rate, with the paper's plunger or by opening the
# jaws vibrating (1 um at 5 kHz: inertial release). Metrics pick_place.transport_error_um (held, at
# the end of the transport), placement_error_um (at rest after the release), damaged.
#   mvsim -m experiment=pick_place
defaults:
  - override /task: pick_place

label: pick_place
object:
  tip_friction: 0.3
place:
  angle: 0.2
record:
  images: none

hydra:
  sweeper:
    params:
      sample_hz: 10,20,30,40
      release.method: plunger,vibration
