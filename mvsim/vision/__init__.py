"""Measurements from rendered frames only: positions, gap, contact, flat field, VBFM, resolution."""
