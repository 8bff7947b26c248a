# The Image Generation Simulator: initial and zoomed views, resolutions, motion range.
defaults:
  - schema
  - _self_
name: preview
