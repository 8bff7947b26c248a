# A large cell (an oocyte or early embryo, ~500 um): softer and more viscous than a gel. Cells fit a
# standard linear solid with the relaxed modulus 0.3-0.6 of the instantaneous one and relaxation
# times of 0.1-10 s: Darling, Zauscher & Guilak, Osteoarthritis Cartilage 14 (2006) and J. Biomech.
# 40 (2007); Hochmuth, J. Biomech. 33 (2000). Here E ~ 4 kPa relaxed at D = 500 um (k ~ E D), twice
# that at once, relaxing in 0.3 s.
#   mvsim object=cell
defaults:
  - paper
  - _self_
stiffness: 2.0              # N/m, relaxed (the reference force squeezes it 33 um: 6.5 %)
relaxation_time: 2.0e-3     # s, Kelvin-Voigt c/k
viscoelastic:
  stiffness: 2.0            # N/m added at once: instantaneous 4.0 N/m
  relaxation_time: 0.3      # s
substrate_friction: 1.0e-6  # N
adhesion:
  work: 0.002               # J/m^2: membranes adhere weakly (2.4 uN pull-off)
