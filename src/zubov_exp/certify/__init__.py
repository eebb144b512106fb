"""Certified level sets of a trained ``V_NN``: which ``{V_NN <= c}`` provably (formal) or with
high confidence (statistical) lie in the domain of attraction.

- :func:`certify_formal` -- interval branch and bound, 2-D (van der Pol), a proof
- :func:`certify_statistical` -- any dimension, a Clopper-Pearson bound on fresh samples
"""

from zubov_exp.certify.formal import CertificationError, FormalCertificate, certify_formal
from zubov_exp.certify.statistical import StatisticalCertificate, certify_statistical

__all__ = ["CertificationError", "FormalCertificate", "StatisticalCertificate", "certify_formal",
           "certify_statistical"]
