# Pick and place (paper Sec. 6): the episode with a transport between hold and release that carries
# the held object to place.position through the camera (mvsim/control/transport.py). The jaws' faces
# must grip (object.tip_friction > 0) to carry it along them.
#   mvsim task=pick_place object.tip_friction=0.3 [place.position=[5.05e-3,-0.1e-3]]
defaults:
  - schema
  - _self_
name: pick_place
