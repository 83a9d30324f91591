#!/usr/bin/python3
"""Bit-for-bit comparison of two delassus run files: every dataset and attribute except the
wall-clock series /timeseries/seconds_* and the provenance records /provenance/*.
Usage: h5compare.py A.h5 B.h5 (exit 1 on a difference)."""
import sys

import h5py
import numpy as np


def items(f):
    out = {}

    def visit(name, obj):
        out[name] = obj

    f.visititems(visit)
    return out


def skipped(name):
    # Wall-clock series, and /provenance: how each run was made (a restarted file has a record
    # per run, options with -checkpoint_restart, perhaps another commit); the data is compared.
    return name.startswith("timeseries/seconds_") or name == "provenance" or name.startswith("provenance/")


def compare(pa, pb):
    """Returns a list of differences (empty when identical)."""
    diffs = []
    with h5py.File(pa, "r") as a, h5py.File(pb, "r") as b:
        ia, ib = items(a), items(b)
        for name in sorted(set(ia) | set(ib)):
            if skipped(name):
                continue
            if name not in ia or name not in ib:
                diffs.append(f"{name}: only in {'A' if name in ia else 'B'}")
                continue
            oa, ob = ia[name], ib[name]
            if isinstance(oa, h5py.Dataset) != isinstance(ob, h5py.Dataset):
                diffs.append(f"{name}: dataset in one file, group in the other")
                continue
            if isinstance(oa, h5py.Dataset):
                va, vb = oa[()], ob[()]
                if isinstance(va, np.ndarray):
                    same = va.shape == vb.shape and va.dtype == vb.dtype and va.tobytes() == vb.tobytes()
                else:
                    same = va == vb
                if not same:
                    diffs.append(f"{name}: values differ" + (
                        f" (max |a-b| {np.nanmax(np.abs(va - vb)):.3g})"
                        if isinstance(va, np.ndarray) and va.shape == vb.shape and va.dtype.kind == "f" else ""))
            for k in sorted(set(oa.attrs) | set(ob.attrs)):
                if k not in oa.attrs or k not in ob.attrs:
                    diffs.append(f"{name}@{k}: attribute only in one file")
                elif np.asarray(oa.attrs[k]).tobytes() != np.asarray(ob.attrs[k]).tobytes():
                    diffs.append(f"{name}@{k}: attribute differs")
        for k in sorted(set(a.attrs) | set(b.attrs)):
            if np.asarray(a.attrs.get(k, -1)).tobytes() != np.asarray(b.attrs.get(k, -1)).tobytes():
                diffs.append(f"/@{k}: root attribute differs")
    return diffs


if __name__ == "__main__":
    d = compare(sys.argv[1], sys.argv[2])
    for line in d:
        print(line)
    print("identical" if not d else f"{len(d)} difference(s)")
    sys.exit(1 if d else 0)
