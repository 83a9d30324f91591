"""The rows of tests/solvers/expected.csv (and of fc-compare --matrix-rows files)."""


def read_table(path):
    """Rows of expected.csv as dicts; options is the rest of the line (may contain commas)."""
    keys = ["solver", "problem", "ranks", "rtol", "max_it", "expect", "options"]
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#") or line.startswith("solver,"):
                continue
            rows.append(dict(zip(keys, [c.strip() for c in line.split(",", 6)])))
    return rows
