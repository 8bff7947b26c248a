# The paper's object (Sec. 2.1, Eq. 6): a ~500 um soft ball, linear elastic, k = 2.7778 N/m, so that
# F = -2.7778 L + 0.0013889. Its assumption, stated as such: the material relaxes within a fraction
# of a millisecond (Kelvin-Voigt retardation 0.5 ms), elastic against every control period.
#   mvsim object=paper   (the default; object=hydrogel and object=cell are viscoelastic)
defaults:
  - schema
  - _self_
diameter: 500.0e-6          # m
stiffness: 2.7778           # N/m (paper Eq. 6); about E D for E ~ 5.5 kPa, a soft hydrogel
position: [5.2e-3, -0.2e-3, 5.0e-3]  # m (paper Fig. 19)
density: 1000.0             # kg/m^3, water-like: 65 ng
relaxation_time: 0.5e-3     # s, Kelvin-Voigt c/k
viscoelastic:
  stiffness: 0.0            # N/m: no Maxwell arm, no stress relaxation
  relaxation_time: 0.0      # s
substrate_friction: 2.0e-6  # N
adhesion:
  model: jkr                # soft and large: Tabor parameter ~1e4 (mvsim/sim/softobject.py)
  work: 0.02                # J/m^2: JKR pull-off 1.5 pi R w = 23.6 uN on a flat tip
  tip_radius: null          # m; null: a flat tip
  edge_radius: 1.0e-6       # m, a microfabricated edge: 0.09 uN pull-off there
  range: 100.0e-9           # m, the cohesive zone: the surface lets go this far off the tip
  variation: 0.1            # tip-to-tip spread of the pull-off force
