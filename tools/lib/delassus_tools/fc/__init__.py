"""Frictional-contact tools: FCLIB files and the independent residual (fclib), delassus-fc runs
(run), the solver records of a run file (runfile), solver studies (study)."""
from . import fclib, run, runfile, study  # noqa: F401
