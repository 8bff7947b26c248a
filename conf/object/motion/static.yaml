# The paper's object: it lies still on the substrate unless a part pushes it.
#   mvsim object/motion=static   (the default)
defaults:
  - schema
  - _self_
model: static
thermal: false
