# Thermal agitation only: a free object diffuses at D = k_B T / (6 pi eta R) (Stokes-Einstein):
# 0.86 nm^2/ms for the 500 um object in water (invisible at 1 um per pixel), 43 nm^2/ms at 10 um.
#   mvsim medium=water object/motion=brownian object.substrate_friction=0
defaults:
  - schema
  - _self_
model: static
thermal: true
