"""The reproduction of the thesis: what only ``snakemake`` needs, on top of the library.

Nothing in the library (every other package of :mod:`skyline`) imports this package; it
uses the library. Kept empty on purpose: the workflow's scripts import
:mod:`skyline.experiments.workflow` before anything else (it pauses the garbage collector
through a job's imports), so this ``__init__`` must import nothing.

Modules
-------
workflow          the only module that knows the ``snakemake`` object (logging, run records)
thesis            every value the thesis reports, keyed by table and row
crossval          cross-validation grouped by camera place on real photos (the context detector)
segment_crossval  chapter 6 on real photos by grouped cross-validation (Tables 6.1-6.3)
selection         the choice of the shipped ``skyline detect`` model and its verifiers' paths
geoloc            the experiment loops of chapter 7 (synthetic and real photos)
realism           how close the synthetic scenes come to real photos
collection_figure the summary sheet of a detected photo collection
run_time          where a workflow run's time went (critical path, idle cores)
report            the report's assembly and its table and figure builders by chapter
"""
