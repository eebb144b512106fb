# Reversed van der Pol oscillator, Example 1 of Kang, Sun & Xu.
_target_: zubov_exp.systems.vdp.ReversedVanDerPol
mu: 1.0      # damping of the oscillator (paper: 1)
box: 3.0     # default region [-box, box]^2 (paper leaves it open; the DOA fits in [-2.1, 2.7])
