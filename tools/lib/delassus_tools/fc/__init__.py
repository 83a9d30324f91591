"""Frictional-contact tools: FCLIB files and the independent residual (fclib), delassus-fc runs
(run), solver studies (study)."""
from . import fclib, run, study  # noqa: F401
