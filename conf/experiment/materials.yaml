# @package _global_
# Issue 22: what the object's material does to vision-based force measurement. The paper assumes a
# linear elastic object (object=paper, Eq. 6); a hydrogel bead and a cell are viscoelastic (standard
# linear solids, conf/object/). Each runs the whole episode at 10-40 Hz: its own calibration, the
# force control and hold through VBFM, the release. The report compares the calibration line, the
# VBFM error, the force settling and the true force's drift in hold.
#   mvsim -m experiment=materials
defaults:
  - override /task: episode

label: materials
record:
  images: none

hydra:
  sweeper:
    params:
      object: paper,hydrogel,cell
      sample_hz: 10,20,30,40
