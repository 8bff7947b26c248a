# @package _global_
# A 500 um bead of the paper's material: its stiffness scales as E D (the paper's 2.7778 N/m at
# 500 um), and the reference force as E D^2, so that every size is squeezed by the same share of
# its diameter (4.7 %). Used by experiment=brownian; the gripper stays the paper's.
object:
  diameter: 500.0e-6
  stiffness: 2.7778
reference_force: 6.5e-05
