#!/usr/bin/python3
"""tools/sb-reproduce's runs start: every command line of every set (--dry-run) is run for one
step from the gas (a restart's checkpoint replaced by a fresh cell), so a misspelt or refused
option (the unused-option check, the case's own checks) fails here, not hours into a queue.
Their cells are the ones the docs say: the robustness cells keep the reference system's grains
per footprint area (the same filling height), the W_top(H) cells have N in proportion to H on the
reference footprint, the second seeds differ from the first, runs that share a directory are one run."""
import os
import re
import shlex
import shutil
import signal
import subprocess
import time

import harness
from harness import check
from sbtest import BIN, DELASSUS, SRC

SETS = ["small", "small-gravity", "height", "height-gravity", "dt", "ref", "ref-gravity", "ref-s2",
        "ref-gravity-s2", "ref-height", "ref-height-gravity", "robust", "solver-path", "ranks"]
WORK = os.path.join(BIN, "tests", "split_bottom", "reproduce")
CELL = re.compile(r"split_bottom: (\d+) grains, \d+ glued, lx ([\d.e-]+) ly ([\d.e-]+) m")


def dry_run():
    p = subprocess.run(["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--dry-run", "--build", BIN,
                        "--out", os.path.join(WORK, "out"), *SETS], capture_output=True, text=True, timeout=60)
    if p.returncode:
        harness.fail(f"sb-reproduce --dry-run exited {p.returncode}:\n{p.stderr}")
    return [shlex.split(l) for l in p.stdout.splitlines() if l.strip()]


def one_step(argv, where):
    """The run's options on a fresh cell for one step in `where`: (N, lx, ly) of its cell."""
    exe = argv.index(DELASSUS)  # after a launcher (mpiexec ...): run on one rank here
    opts, k = [], exe + 1
    while k < len(argv):
        if argv[k] == "-checkpoint_restart":
            k += 2
            continue
        if argv[k] in ("-output_dir", "-checkpoint_dir"):
            opts += [argv[k], os.path.join(where, argv[k][1:])]
            k += 2
            continue
        opts.append(argv[k])
        k += 1
    p = subprocess.run([DELASSUS, *opts, "-run_steps", "1", "-run_progress_seconds", "0"], capture_output=True,
                       text=True, timeout=120)
    check(p.returncode == 0, f"{shlex.join(argv[exe + 1:])}\n  exits {p.returncode}: {p.stderr.strip()[-500:]}")
    m = CELL.search(p.stdout + p.stderr)
    return (int(m.group(1)), float(m.group(2)), float(m.group(3))) if m else None


class Reproduce(harness.TestCase):
    def test_every_run_starts(self):
        shutil.rmtree(WORK, ignore_errors=True)
        runs = dry_run()
        check(len(runs) >= 40, f"{len(runs)} runs listed")
        by_dir = {}
        for a in runs:  # sets share a preparation (ranks and solver-path, robust and ref): the same run
            by_dir.setdefault(a[a.index("-output_dir") + 1], []).append(a)
        for d, cmds in by_dir.items():
            check(all(c == cmds[0] for c in cmds), f"the runs into {d} are one run: {[shlex.join(c) for c in cmds]}")
        cells = {}
        for i, (d, cmds) in enumerate(by_dir.items()):
            cells[os.path.relpath(d, os.path.join(WORK, "out"))] = one_step(cmds[0], os.path.join(WORK, f"{i:02d}"))
        print("\n".join(f"{n}: N {c[0]}, {c[1] * 1e3:g} x {c[2] * 1e3:g} R_max" for n, c in cells.items() if c))
        ref = cells["ref-prep"]
        per_area = ref[0] / (ref[1] * ref[2])
        for name in ("robust/lx40-prep", "robust/lx120-prep", "robust/ly12.5-prep", "robust/ly50-prep"):
            n, lx, ly = cells[name]
            check(abs(n / (lx * ly) / per_area - 1) < 1e-9, f"{name}: N {n} on {lx} x {ly} m keeps the ref's "
                  f"{ref[0]} grains on {ref[1]} x {ref[2]} m (the same filling height)")
        for g in ("ref-height", "ref-height-gravity"):
            hs = {float(m.group(1)): cells[n][0] for n in cells if (m := re.fullmatch(rf"{g}/H([\d.]+)-s1", n))}
            # the ref runs (H 24.1) are the series' middle height
            check(sorted(hs) == [8, 15, 32, 40], f"{g}: heights {sorted(hs)}")
            for H, n in hs.items():
                check(abs(n / hs[40] / (H / 40) - 1) < 2e-3, f"{g} H {H}: N {n} in proportion to H "
                      f"(H 40: {hs[40]})")
                check(cells[f"{g}/H{H:g}-s2"][0] == n, f"{g} H {H}: seed 2 has the same N")
                check(cells[f"{g}/H{H:g}-s2"][1:] == (0.08, 0.025), f"{g} H {H}: on the reference footprint")
        # 5 v_shear at the ref run's lambda per step (v_shear dt: at the ref's dt fast grains outran the
        # alert distance at lambda 21), v_shear / 5 at the ref's dt (at dt x 5 every step hit the sweep
        # cap), both at the ref's accuracy relative to v_shear (atol / v_shear)
        with open(os.path.join(SRC, "cases", "split-bottom-ref.yaml")) as f:
            ref_yaml = f.read()
        ref_dt = float(re.search(r"^world:\s*\n\s+dt:\s*(\S+)", ref_yaml, re.M).group(1))
        ref_atol = float(re.search(r"^fc:\s*\n(?:\s+\w+:.*\n)*?\s+atol:\s*(\S+)", ref_yaml, re.M).group(1))
        def opt(a, o, default=None):
            return a[a.index(o) + 1] if o in a else default

        for name, factor, lam_step in (("v5", 5.0, 1.0), ("v0.2", 0.2, 0.2)):
            a = by_dir[os.path.join(WORK, "out", "robust", name)][0]
            v, dt, atol = float(opt(a, "-sb_v_shear")), float(opt(a, "-world_dt", ref_dt)), float(opt(a, "-fc_atol"))
            check(abs(v / (0.007 * factor) - 1) < 1e-12, f"robust/{name}: v_shear {v}")
            check(abs(v * dt / (0.007 * ref_dt) / lam_step - 1) < 1e-9, f"robust/{name}: v_shear {v} x dt {dt}: "
                  f"{lam_step} x the ref's lambda per step (0.007 x {ref_dt})")
            check(abs(atol / v / (ref_atol / 0.007) - 1) < 0.01, f"robust/{name}: atol {atol} / v_shear {v} against "
                  f"the ref's {ref_atol} / 0.007")
        # the rate step continues the ref run where it ended, in the same windows
        a = by_dir[os.path.join(WORK, "out", "robust", "v0.2")][0]
        r = by_dir[os.path.join(WORK, "out", "ref")][0]
        check(opt(a, "-checkpoint_restart") == os.path.join(WORK, "out", "ref", "ckpt")
              and all(opt(a, o) == opt(r, o) for o in ("-sb_seed", "-sb_preshear_lambda", "-sb_window_lambda"))
              and int(opt(a, "-sb_windows")) > int(opt(r, "-sb_windows")),
              f"robust/v0.2 continues ref from its checkpoint, windows {opt(r, '-sb_windows')} -> {opt(a, '-sb_windows')}")
        # every robustness run goes on to the ref runs' lambda 140: its own options, its checkpoint, the ref's windows
        same = ("-sb_lx", "-sb_ly", "-sb_n", "-fc_atol", "-sb_seed", "-sb_v_shear", "-world_dt", "-case_name",
                "-sb_preshear_lambda", "-sb_window_lambda")
        for name in ("v5", "lx40", "ly12.5", "lx120", "ly50"):
            a = by_dir[os.path.join(WORK, "out", "robust", name + "-140")][0]
            b = by_dir[os.path.join(WORK, "out", "robust", name)][0]
            check(opt(a, "-checkpoint_restart") == os.path.join(WORK, "out", "robust", name, "ckpt")
                  and all(opt(a, o) == opt(b, o) for o in same) and opt(a, "-sb_windows") == opt(r, "-sb_windows")
                  and int(opt(a, "-sb_windows")) > int(opt(b, "-sb_windows")),
                  f"robust/{name}-140 continues robust/{name} to the ref's {opt(r, '-sb_windows')} windows")
        # the tallest cell's seed 1 goes on to lambda 160: the series run's options and checkpoint, more windows
        for g in ("ref-height", "ref-height-gravity"):
            a = by_dir[os.path.join(WORK, "out", g, "H40-s1-160")][0]
            b = by_dir[os.path.join(WORK, "out", g, "H40-s1")][0]
            def rest(c, drop=("-sb_windows", "-checkpoint_restart", "-output_dir", "-checkpoint_dir")):
                out, i = [], 0
                while i < len(c):
                    if c[i] in drop:
                        i += 2
                    else:
                        out.append(c[i])
                        i += 1
                return out
            check(opt(a, "-checkpoint_restart") == os.path.join(WORK, "out", g, "H40-s1", "ckpt")
                  and rest(a) == rest(b) and (int(opt(b, "-sb_windows")), int(opt(a, "-sb_windows"))) == (4, 8),
                  f"{g}/H40-s1-160 continues {g}/H40-s1 with its options to 8 windows: {shlex.join(a)}")
            # the H 8 rate steps: each seed's run continued at v_shear / 5 and atol / 5 (the same accuracy
            # relative to v_shear), the series run's dt, cell and case, to 8 windows
            for seed in ("1", "2"):
                a = by_dir[os.path.join(WORK, "out", g, f"H8-s{seed}-v0.2")][0]
                b = by_dir[os.path.join(WORK, "out", g, f"H8-s{seed}")][0]
                slow = ("-sb_windows", "-checkpoint_restart", "-output_dir", "-checkpoint_dir", "-fc_atol",
                        "-sb_v_shear", "-fc_max_it")
                check(opt(a, "-checkpoint_restart") == os.path.join(WORK, "out", g, f"H8-s{seed}", "ckpt")
                      and rest(a, slow) == rest(b, slow) and opt(a, "-sb_seed") == seed
                      and (int(opt(b, "-sb_windows")), int(opt(a, "-sb_windows"))) == (4, 8)
                      and opt(b, "-sb_v_shear") is None and float(opt(a, "-sb_v_shear")) == 0.007 / 5
                      and abs(float(opt(a, "-fc_atol")) / float(opt(b, "-fc_atol")) - 0.2) < 1e-9,
                      f"{g}/H8-s{seed}-v0.2 continues {g}/H8-s{seed} at v_shear / 5, atol / 5: {shlex.join(a)}")
        seeds = {a[a.index("-sb_seed") + 1] for a in runs if "/ref-s2" in a[a.index("-output_dir") + 1]}
        check(seeds == {"2"}, f"ref-s2 runs prepared from seed 2 (got {seeds})")

    def test_status(self):
        """--status reads each run's state from --out alone: done, stopped with or without a
        checkpoint at its log's last step, not started."""
        out = os.path.join(WORK, "status")
        shutil.rmtree(out, ignore_errors=True)
        for d in ("ref-prep", "ref/ckpt", "small"):
            os.makedirs(os.path.join(out, d))
        open(os.path.join(out, "ref-prep", "run.h5"), "w").close()
        open(os.path.join(out, "ref", "ckpt", "slot-0.ckpt"), "w").close()
        with open(os.path.join(out, "ref.log"), "w") as f:
            f.write("step     100 [preshear] t 0.2 s lambda 2.800 contacts 9 fc it 3 res 1e-5 | 2 steps/s\n"
                    "step     136 [preshear] t 0.27 s lambda 3.808 contacts 9 fc it 3 res 1e-5 | 2 steps/s, left 4200 s\n")
        with open(os.path.join(out, "small.log"), "w") as f:
            f.write("split_bottom: 2000 grains\n")
        p = subprocess.run(["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--status", "--build",
                            os.path.join(WORK, "no-build"), "--out", out, "ref", "small", "ref-gravity"],
                           capture_output=True, text=True, timeout=60)
        check(p.returncode == 0, f"--status exits {p.returncode}: {p.stderr}")
        got = {l.split()[0]: " ".join(l.split()[1:]) for l in p.stdout.splitlines()}
        want = {"ref-prep": "done", "ref": "stopped at step 136, lambda 3.808 (restarts from its checkpoint)",
                "small": "stopped at its start, no checkpoint (starts again)",
                "ref-gravity-prep": "not started", "ref-gravity": "not started"}
        check(got == want, f"--status printed\n{p.stdout}\nwanted {want}")
        # with --results-from, a run not in --out whose stored analysis is there says so; the others as before
        stored = os.path.join(WORK, "status-stored")
        os.makedirs(os.path.join(stored, "ref"), exist_ok=True)
        open(os.path.join(stored, "ref", "ref-gravity.json"), "w").close()
        open(os.path.join(stored, "ref", "ref.json"), "w").close()
        p = subprocess.run(["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--status", "--out", out,
                            "--results-from", stored, "ref", "small", "ref-gravity"],
                           capture_output=True, text=True, timeout=60)
        got = {l.split()[0]: " ".join(l.split()[1:]) for l in p.stdout.splitlines()}
        path = os.path.join(stored, "ref", "ref-gravity.json")   # printed relative to the source tree when inside it
        path = os.path.relpath(path, SRC) if path.startswith(os.path.join(SRC, "")) else path
        want["ref-gravity"] = "not here; stored analysis " + path
        check(got == want, f"--status --results-from printed\n{p.stdout}\nwanted {want}")
        # a process writing into ref (its command line names -output_dir <out>/ref), running, then paused
        # ("; true": bash would exec a lone command and lose its arguments)
        proc = subprocess.Popen(["bash", "-c", "sleep 60; true", "run", "-output_dir", os.path.join(out, "ref")])
        try:
            for sig, state in ((None, "running: step 136, lambda 3.808, left 4200 s"),   # the time left while it runs
                               (signal.SIGSTOP, f"paused (SIGSTOP; kill -CONT {proc.pid}): step 136, lambda 3.808")):
                if sig:
                    proc.send_signal(sig)
                    time.sleep(0.5)
                p = subprocess.run(["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--status", "--out", out, "ref"],
                                   capture_output=True, text=True, timeout=60)
                line = [l for l in p.stdout.splitlines() if l.split()[0] == "ref"][0]
                check(" ".join(line.split()[1:]) == state, f"--status with the run's process {state.split()[0]}: {line}")
        finally:
            proc.kill()
            proc.wait()

    def test_pack_and_unpack(self):
        """--pack carries what the unfinished runs need (the newest slot and log of a run under way,
        the finished run a run not begun starts from) and nothing else; --unpack into a new --out
        and the run restarts from the carried slot."""
        root = os.path.join(WORK, "carry")
        shutil.rmtree(root, ignore_errors=True)
        out, out2, build = (os.path.join(root, n) for n in ("out", "out2", "build"))

        def touch(rel, age=0):
            f = os.path.join(out, rel)
            os.makedirs(os.path.dirname(f), exist_ok=True)
            with open(f, "w") as h:
                h.write(rel + "\n")
            t = time.time() - age
            os.utime(f, (t, t))
        touch("ref-height/H8-s1/ckpt/slot-0.ckpt", age=100)   # under way: slot 1 is the newer
        touch("ref-height/H8-s1/ckpt/slot-1.ckpt")
        touch("ref-height/H8-s1.log")
        touch("ref-height/H15-s1/run.h5")                      # finished: stays
        touch("ref-height/H15-s1/ckpt/slot-0.ckpt")
        touch("ref-prep/run.h5")                               # ref not begun starts from it
        touch("ref-prep/ckpt/slot-0.ckpt")
        os.makedirs(build)
        with open(os.path.join(build, "delassus"), "w") as f:   # records its command line
            f.write(f'#!/bin/sh\necho "$@" >> {root}/calls\necho "step 1 of the restart"\n')
        os.chmod(os.path.join(build, "delassus"), 0o755)
        tool = ["bash", os.path.join(SRC, "tools", "sb-reproduce"), "--build", build]
        pack = os.path.join(root, "carry.tar.xz")
        only = "ref-height/H8-s1,ref-height/H15-s1,ref-height/H32-s1,ref-prep,ref"
        p = subprocess.run([*tool, "--out", out, "--pack", pack, "--only", only, "ref-height", "ref"],
                           capture_output=True, text=True, timeout=60)
        check(p.returncode == 0, f"--pack exits {p.returncode}: {p.stderr}")
        got = sorted(subprocess.run(["tar", "-tJf", pack], capture_output=True, text=True).stdout.split())
        want = sorted(["ref-height/H8-s1/ckpt/slot-1.ckpt", "ref-height/H8-s1.log", "ref-prep/run.h5",
                       "ref-prep/ckpt/slot-0.ckpt"])
        check(got == want, f"packed {got}, wanted {want}")
        check(not os.path.exists(os.path.join(root, "calls")), "--pack ran nothing")
        p = subprocess.run([*tool, "--out", out2, "--unpack", pack, "--only", "ref-height/H8-s1", "ref-height"],
                           capture_output=True, text=True, timeout=60)
        check(p.returncode == 0, f"--unpack exits {p.returncode}: {p.stderr}")
        with open(os.path.join(root, "calls")) as f:
            calls = [shlex.split(l) for l in f]
        check(len(calls) == 1 and calls[0][calls[0].index("-checkpoint_restart") + 1] == os.path.join(out2, "ref-height", "H8-s1", "ckpt"),
              f"the unpacked run restarts from its slot: {calls}")
        with open(os.path.join(out2, "ref-height", "H8-s1.log")) as f:
            log = f.read().splitlines()
        check(len(log) == 3 and log[0] == "ref-height/H8-s1.log" and log[1].startswith("sb-reproduce: restart ")
              and log[2] == "step 1 of the restart", f"the restart appends to the carried log: {log}")
        p = subprocess.run([*tool, "--out", out2, "--unpack", pack, "ref-height", "--only", "none"],
                           capture_output=True, text=True, timeout=60)
        check(p.returncode == 2 and "failed (a file there already?)" in p.stderr,
              f"a second --unpack over the same files is refused: {p.returncode} {p.stderr}")


if __name__ == "__main__":
    harness.main()
