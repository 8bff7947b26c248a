# The medium oscillates harmonically along a direction (a pumped or vibrating liquid): a free
# object follows it, 20 um of amplitude at 0.5 Hz along world x.
#   mvsim medium=water object/motion=oscillation object.substrate_friction=0
defaults:
  - schema
  - _self_
model: oscillation
amplitude: 2.0e-5     # m
frequency: 0.5        # Hz
direction: 0.0        # rad from world x
thermal: false
