# @package _global_
# Beyond the paper (Sec. 6, "camera motion control and autofocus"): after the zoom the lens starts
# off focus and searches its focus distance on the frames alone; each method from several start
# offsets (the zoomed view's depth of field is tens of um: 170 um blurs by 8.5 px). Metrics
# autofocus.frames, time_s, start_error_um and focus_error_um. The offsets are off the searches' grids
# (multiples of 12.5 um would land a hill climb or a sweep on the focus exactly).
#   mvsim -m experiment=autofocus
defaults:
  - override /camera: microscope

label: autofocus
stop_after: camera_control

hydra:
  sweeper:
    params:
      camera.autofocus.method: sweep,hill_climb
      camera.autofocus.measure: laplacian,tenengrad
      camera.autofocus.start_offset: -2.3e-4,-1.3e-4,-7.0e-5,4.0e-5,1.1e-4,1.7e-4
