# 40 repeated length measurements of one scene (paper Fig. 9).
defaults:
  - schema
  - _self_
name: stability
