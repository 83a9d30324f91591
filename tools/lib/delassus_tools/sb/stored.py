"""Stored analyses: the runs of an earlier sb-analyze results.json joining a series as they were
analysed, so that runs made on different machines (whose run files are not all at hand) combine.
Refused where the stored numbers would not be those this analysis computes from the run file."""
import dataclasses
import json
import os

from .fields import SBInputError
from .fit import Options

OPTION_FLAGS = {f.name: "--" + f.name.replace("_", "-") for f in dataclasses.fields(Options)}


def is_stored(path):
    return path.endswith(".json")


def load_stored(path, opts, windows, lambda_min):
    """The per-run numbers in results.json PATH; raises SBInputError naming the file and the mismatch.
    windows, lambda_min: this analysis's selection. With windows 'all' a stored run may have been
    analysed over any selection that begins at or after lambda_min; otherwise its selection must
    be this one."""
    if not os.path.exists(path):
        raise SBInputError(f"{path}: no such file")
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise SBInputError(f"{path}: not a readable JSON file ({e})") from None
    if not isinstance(data, dict) or not isinstance(data.get("runs"), list) or "analysis_options" not in data:
        raise SBInputError(f"{path}: not an sb-analyze results.json (no 'runs' list and 'analysis_options')")
    stored = data["analysis_options"]
    for name, flag in OPTION_FLAGS.items():
        have, want = stored.get(name), getattr(opts, name)
        if have != want:
            raise SBInputError(f"{path}: analysed with {flag} {have}, this analysis uses {want} "
                               f"(analyse its run file again)")
    if windows != "all" and (stored.get("windows"), stored.get("lambda_min")) != (windows, lambda_min):
        raise SBInputError(f"{path}: analysed over --windows {stored.get('windows')} --lambda-min "
                           f"{stored.get('lambda_min')}, this analysis selects --windows {windows} "
                           f"--lambda-min {lambda_min}")
    runs = []
    for r in data["runs"]:
        begins = [w["lambda_begin"] for w in r.get("windows", []) if w.get("lambda_begin") is not None]
        if not begins:
            raise SBInputError(f"{path}: run {r.get('label')} has no windows")
        if lambda_min is not None and min(begins) < lambda_min - 1e-6:
            raise SBInputError(f"{path}: run {r['label']} was analysed from lambda {min(begins):.4g}; "
                               f"--lambda-min {lambda_min:g} asks for windows from there on "
                               f"(analyse its run file again)")
        runs.append(dict(r, stored_analysis=os.path.abspath(path)))
    return runs
