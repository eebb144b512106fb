"""Plotting: functions that take arrays and a path and write a PNG; no computation."""
