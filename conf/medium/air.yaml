# Air at 20 C (the paper's setting): Stokes drag 6 pi eta R = 85 nN s/m on the 500 um object,
# far below what the substrate's friction holds; the adhesion as the object preset gives it.
#   mvsim medium=air   (the default; medium=water)
defaults:
  - schema
  - _self_
name: air
viscosity: 1.81e-5     # Pa s
temperature: 293.15    # K
density: 1.204      # kg/m^3
adhesion_factor: 1.0
