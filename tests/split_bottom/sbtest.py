"""Helpers of the split-bottom CTest scripts: run delassus on the tiny cell, read its file."""
import os
import subprocess

import h5py
import numpy as np

import harness

SRC = os.environ.get("DELASSUS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("DELASSUS_BINARY_DIR", os.path.join(SRC, "build"))
DELASSUS = os.path.join(BIN, "delassus")
TINY = os.path.abspath(os.path.join(SRC, "tests", "split_bottom", "tiny.yaml"))
WORK = os.path.join(BIN, "tests", "split_bottom")
PREP = os.path.join(WORK, "prep")  # the prepared tiny cell (test sb_prepare)
# Options of the preparation run; other tests restart from its checkpoint.
PREP_OPTS = ["-options_file_yaml", TINY, "-sb_stop_after", "prepared", "-checkpoint_dir", "ckpt",
             "-checkpoint_every", "200", "-output_dir", "out"]


def run(cwd, opts, expect_rc=0):
    """Runs delassus in cwd (created) and returns (returncode, stdout+stderr)."""
    os.makedirs(cwd, exist_ok=True)
    p = subprocess.run([DELASSUS] + opts, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if expect_rc is not None and p.returncode != expect_rc:
        print(p.stdout[-4000:])
        harness.fail(f"delassus {' '.join(opts)} in {cwd}: exit status {p.returncode}, expected {expect_rc}")
    return p.returncode, p.stdout


def timeseries(path):
    with h5py.File(path, "r") as f:
        return {k: np.asarray(v[...]) for k, v in f["timeseries"].items() if isinstance(v, h5py.Dataset) and v.ndim == 1}

