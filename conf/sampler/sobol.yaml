# Scrambled Sobol points in a box; low/high null = the system's default region.
kind: sobol
n: 4096
seed: 0
low: null
high: null
