# Small jobs run on the submitting node, not through the cluster's scheduler: each
# would pay its start-up cost (13-15 s per dependent step on SLURM) for seconds of
# work. fields (coarse-graining of every snapshot) stays a cluster job.
# No effect when running locally.


localrules:
    bands,
    ensemble,
    scaling,
    figures,
    report,
