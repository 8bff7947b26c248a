# A channel flow along +x (Poiseuille: v = v_max (1 - (2 (y - y_c) / w)^2)), as cells in a
# microchannel; the object centred on the channel's line is carried at v_max.
#   mvsim medium=water object/motion=flow object.substrate_friction=0
defaults:
  - schema
  - _self_
model: flow
max_velocity: 2.0e-5      # m/s on the centre line
channel_centre: -0.2e-3   # m, world y (the object's)
channel_width: 2.0e-3     # m
thermal: false
