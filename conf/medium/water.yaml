# Water at 20 C (paper Sec. 6: grasping "in a liquid environment"): 55x the drag of air, and a tenth
# of the work of adhesion (the Hamaker constant across water; no capillary bridge): mvsim/schema/material.py.
#   mvsim medium=water
defaults:
  - schema
  - _self_
name: water
viscosity: 1.002e-3    # Pa s
temperature: 293.15    # K
density: 998.2      # kg/m^3
adhesion_factor: 0.1
