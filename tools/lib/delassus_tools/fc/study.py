"""Solver-comparison studies: tables (Markdown, CSV), the Siconos reference of the shared
FCLIB README, and Dolan-More performance profiles."""
import csv
import math
import re

import numpy as np


def markdown_table(header, rows, align=None):
    """A GitHub Markdown table; align is a list of 'l'/'r' per column (default: left)."""
    align = align or ["l"] * len(header)
    sep = ["---:" if a == "r" else "---" for a in align]
    lines = ["| " + " | ".join(str(h) for h in header) + " |", "|" + "|".join(sep) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def read_siconos_reference(readme):
    """{problem: {column: iterations or None (did not converge)}} and the column names, from the
    table of ../shared/fclib/README.md (| file | contacts | mu | NSGS | NSN_AC | ...)."""
    cols, ref = None, {}
    with open(readme) as f:
        for line in f:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not line.lstrip().startswith("|") or len(cells) < 4:
                continue
            if cells[0] == "file":
                cols = cells[3:]
                continue
            if cols is None or set(cells[0]) <= set("-: "):
                continue
            ref[cells[0]] = {c: (int(v) if re.fullmatch(r"\d+", v) else None) for c, v in zip(cols, cells[3:])}
    return ref, cols or []


def performance_profile(costs):
    """Dolan-More profile. costs: {solver: [cost per problem, inf/None = failed]} (same problem
    order). Returns (taus, {solver: rho(tau)}): rho = fraction of problems solved within a
    factor tau of the best solver on that problem."""
    names = list(costs)
    c = np.array([[math.inf if v is None else float(v) for v in costs[s]] for s in names])
    best = np.min(c, axis=0)
    ok = np.isfinite(best) & (best > 0)
    ratios = np.where(np.isfinite(c[:, ok]), c[:, ok] / best[ok], math.inf)
    finite = ratios[np.isfinite(ratios)]
    tmax = max(2.0, float(finite.max()) * 1.05) if finite.size else 2.0
    taus = np.unique(np.concatenate([[1.0], np.sort(finite), [tmax]]))
    nprob = c.shape[1]
    rho = {s: np.array([np.sum(ratios[k] <= t) / nprob for t in taus]) for k, s in enumerate(names)}
    return taus, rho


def plot_profile(path, taus, rho, title, xlabel="τ (cost / best cost, log scale)"):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    for s, y in rho.items():
        ax.step(taus, y, where="post", label=s, linewidth=1.8)
    ax.set_xscale("log", base=2)
    ax.set_xlim(1, taus[-1])
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("fraction of problems solved")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
