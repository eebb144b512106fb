# Uniform samples in a box; low/high null = the system's default region.
kind: uniform
n: 3000
seed: 0
low: null
high: null
