# A hydrogel microbead (e.g. alginate, agarose or PEG, ~500 um): viscoelastic, a standard linear
# solid. Micro-indentation of such gels gives an instantaneous modulus about twice the relaxed one,
# relaxing over 0.1-10 s (poro- and viscoelastic): Hu, Zhao, Vlassak & Suo, Appl. Phys. Lett. 96,
# 121904 (2010); Cheng & Yang, J. Mater. Res. 27 (2012). Relaxed squeeze stiffness as the paper's
# ball (E ~ 5 kPa at D = 500 um), the arm doubling it at once and relaxing in 1 s.
#   mvsim object=hydrogel
defaults:
  - paper
  - _self_
stiffness: 2.7778           # N/m, relaxed
relaxation_time: 1.0e-3     # s, Kelvin-Voigt c/k (the fast, viscous part)
viscoelastic:
  stiffness: 2.7778         # N/m added at once: instantaneous 5.56 N/m
  relaxation_time: 1.0      # s
adhesion:
  work: 0.01                # J/m^2, a hydrated surface adheres less
