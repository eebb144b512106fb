"""Studies beside the app: each a module run as ``python -m zubov_exp.studies.NAME`` and a
``dvc.yaml`` stage whose JSON lands in ``paper_figures/metrics/studies/`` (the two summaries
write the damping and ablation figures and tables). They read committed files (the shipped
model, the metrics that name the data sets) and regenerate a missing data set through the
app's keyed, resumable ``generate`` stage (:func:`zubov_exp.studies.common.load_sets`)."""
