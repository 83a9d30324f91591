"""Running delassus-fc and reading what it prints (-fc_json lines, -fc_monitor lines)."""
import json
import os
import re
import shlex
import shutil
import subprocess

MONITOR = re.compile(r"^\s*(\S*) (\S+) it\s+(\d+) residual (\S+) error (\S+)")

# No core binding: Open MPI binds rank i of every job to core i, so two jobs at once (ctest -j2, a
# benchmark beside a run) would share core 0 while core 1 idles.
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMPI_MCA_hwloc_base_binding_policy": "none"}


def find_delassus_fc(explicit=None):
    """The delassus-fc executable: explicit, $DELASSUS_FC, build dirs of the source tree, PATH."""
    candidates = [explicit, os.environ.get("DELASSUS_FC")]
    if os.environ.get("DELASSUS_BINARY_DIR"):
        candidates.append(os.path.join(os.environ["DELASSUS_BINARY_DIR"], "delassus-fc"))
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    candidates.append(os.path.join(root, "build", "delassus-fc"))
    candidates.append(shutil.which("delassus-fc"))
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    raise FileNotFoundError("delassus-fc not found: build it (cmake --build build) or pass its path")


def split_solver(spec):
    """'newton_fb -fc_newton_pc_type lu' -> ('newton_fb', ['-fc_type', 'newton_fb', '-fc_newton_pc_type', 'lu'])."""
    words = shlex.split(spec)
    if not words or words[0].startswith("-"):
        raise ValueError(f"solver spec {spec!r} must start with the -fc_type name")
    return words[0], ["-fc_type", words[0]] + words[1:]


def parse_json_lines(text):
    """Every line of text that is a JSON object, in order."""
    out = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("{") and line.endswith("}"):
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                pass
    return out


def parse_monitor(text):
    """-fc_monitor lines as a list of solves, each a list of (iteration, residual, error)."""
    solves, last = [], None
    for line in text.splitlines():
        m = MONITOR.match(line)
        if not m:
            continue
        it = int(m.group(3))
        if last is None or it <= last:
            solves.append([])
        solves[-1].append((it, float(m.group(4)), float(m.group(5))))
        last = it
    return solves


def petsc_error_message(stderr):
    """The cause of a failed run: delassus-fc's one line 'delassus-fc: error: <cause>', or from a
    PETSc traceback (-delassus_traceback) the lines after '--- Error Message ---': the error
    class (e.g. 'Floating point exception'), then the message itself."""
    for l in stderr.splitlines():
        if l.startswith("delassus-fc: error: "):
            return l[len("delassus-fc: error: "):].strip()
    lines = [re.sub(r"^\[\d+\]PETSC ERROR: ", "", l).strip() for l in stderr.splitlines() if "PETSC ERROR:" in l]
    for k, l in enumerate(lines):
        if "Error Message" in l and k + 1 < len(lines):
            nxt = lines[k + 2] if k + 2 < len(lines) and not lines[k + 2].startswith("See ") else ""
            return f"{lines[k + 1]}: {nxt}" if nxt else lines[k + 1]
    return (stderr.strip().splitlines() or ["?"])[0]


def run(exe, files, options, ranks=1, mpiexec="mpiexec", timeout=None, check=True):
    """Runs delassus-fc -fc_json on files with options; returns (json objects, stdout, stderr, rc)."""
    cmd = [exe, "-fc_file", ",".join(files), "-fc_json"] + list(options)
    if ranks > 1:
        cmd = [mpiexec, "-n", str(ranks)] + cmd
    env = dict(os.environ, **MPI_ENV)
    if ranks == 1:  # no orted daemon for a singleton: starts faster
        env.setdefault("OMPI_MCA_ess_singleton_isolated", "1")
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if check and p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}")
    return parse_json_lines(p.stdout), p.stdout, p.stderr, p.returncode


def build_of(exe):
    """The commit and build type delassus-fc was built from (its -fc_list_types line)."""
    _, out, _, _ = run(exe, [], ["-fc_list_types"], check=False)
    js = [json.loads(l) for l in out.splitlines() if l.startswith("{")]
    return (js[-1].get("commit", "?"), js[-1].get("build_type", "?")) if js else ("?", "?")
