# ~500 um soft ball: k = 2.7778 N/m gives the paper's Eq. 6, F = -2.7778 L + 0.0013889.
defaults:
  - schema
  - _self_
diameter: 500.0e-6        # m
stiffness: 2.7778         # N/m
position: [5.2e-3, -0.2e-3, 5.0e-3]  # m (paper Fig. 19)
damping_ratio: 0.7
elements: 8               # radial elements: 4 beams through the centre (paper Fig. 3)
mass: 1.0e-4              # kg, numerical (see the schema)
substrate_friction: 2.0e-6  # N
adhesion:
  hamaker: 1.0e-19        # J
  cutoff: 0.4e-9          # m
  range: 5.0e-6           # m, a bond stretched past it breaks
  variation: 0.1          # tip-to-tip spread of the pull-off force
