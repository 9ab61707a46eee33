"""``shoe-floor study``: a whole slip study (hundreds of bags and lab files) analysed as one Dask
task per trial, aggregated into study tables and a study report (docs/study.md)."""
