"""Solver records of a delassus run file: the primary solver's per-step series
(/timeseries/fc_iterations, fc_residual, fc_reason, seconds_solve) and those of the shadow
solvers (/timeseries/shadow/<type>/{iterations, residual, reason, seconds}, -fc_shadow_types),
as the per-problem results fc-compare and fc-history use for FCLIB sets: each step with
contacts is one problem."""
import h5py
import numpy as np

# FCReason codes (solvers/fc.hpp): converged_rtol, converged_atol, converged_trivial.
CONVERGED = (1, 2, 3)


def _primary_type(f):
    """-fc_type of the run, from /options (default nsgs)."""
    if "options" not in f:
        return "nsgs"
    text = f["options"][()]
    text = text.decode() if isinstance(text, bytes) else str(text)
    words = text.split()
    for k, w in enumerate(words[:-1]):
        if w == "-fc_type":
            return words[k + 1]
    return "nsgs"


def read_run(path):
    """{label: {"iterations", "residual", "seconds", "converged", "reason"} arrays over the steps
    that had contacts and a record for every solver}, the steps, and the label of the primary."""
    with h5py.File(path, "r") as f:
        ts = f["timeseries"]
        primary = f"{_primary_type(f)} (primary)"
        out = {primary: {"iterations": ts["fc_iterations"][...].astype(float), "residual": ts["fc_residual"][...],
                         "reason": ts["fc_reason"][...].astype(float), "seconds": ts["seconds_solve"][...]}}
        for t in (ts["shadow"] if "shadow" in ts else {}):
            g = ts["shadow"][t]
            out[t] = {k: g[k][...] for k in ("iterations", "residual", "reason", "seconds")}
        steps = ts["step"][...]
        keep = ts["n_contacts"][...] > 0
    for rec in out.values():  # steps before the shadows began (a restarted run) hold NaN
        keep &= np.isfinite(rec["reason"])
    for rec in out.values():
        for k in list(rec):
            rec[k] = rec[k][keep]
        rec["converged"] = np.isin(rec["reason"], CONVERGED)
    return out, steps[keep], primary
