"""Split-bottom analysis: run files (fields), fits (fit), per-run and series numbers (analysis),
reports (report), ParaView files (xdmf). The figures (plots) are imported on their own: they
need matplotlib."""
from . import analysis, fields, fit, report, xdmf  # noqa: F401
