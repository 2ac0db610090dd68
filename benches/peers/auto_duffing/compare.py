#!/usr/bin/env python3
"""Whole processes side by side (issue 12): AUTO-07p (Debian's auto-07p with gfortran)
continuing the forced Duffing oscillator of studies/duffing_frf.toml in omega over [0.5, 2.5]
with its folds (duf.f90, c.duf: NTST = 20, NCOL = 4, Newton tolerances 1e-10, the coarsest
settings that locate both folds to 1e-8; with AUTO's default 1e-7 the upper fold is 8e-4 off),
against `whirl run studies/duffing_frf.toml --only frf` (H = 7, Hill stability at every point,
located folds, CSV, JSON, SVG, PNG) and `--only frf_shooting` (the same curve by shooting,
rtol 1e-9, monodromy stability). Runs alternate; wall times by perf_counter around each
process; medians. AUTO compiles duf.f90 on its first run, which is not timed.

Usage, from the repository root after `cargo build --release`:
    python3 benches/peers/auto_duffing/compare.py [runs]
"""
import json, os, shutil, statistics, subprocess, sys, tempfile, time

root = os.getcwd()
here = os.path.join(root, "benches", "peers", "auto_duffing")
runs = int(sys.argv[1]) if len(sys.argv) > 1 else 21
work = tempfile.mkdtemp()
for f in ("duf.f90", "c.duf", "duf.auto"):
    shutil.copy(os.path.join(here, f), work)
auto = ["auto-07p", "duf.auto"]
def whirl(analysis):
    return [os.path.join(root, "target", "release", "whirl"), "run",
            os.path.join(root, "studies", "duffing_frf.toml"), "--only", analysis,
            "--out", os.path.join(work, analysis)]
first = subprocess.run(auto, cwd=work, capture_output=True, text=True, check=True).stdout
auto_folds = [float(l.split("=")[1]) for l in first.splitlines() if l.startswith("fold omega")]


def timed(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0


ta, tw, ts = [], [], []
for _ in range(runs):
    ta.append(timed(auto))
    tw.append(timed(whirl("frf")))
    ts.append(timed(whirl("frf_shooting")))
a, w, sh = (statistics.median(t) for t in (ta, tw, ts))


def folds(name):
    events = json.load(open(os.path.join(work, name, name + ".json")))["events"]
    return [round(e["parameter"], 10) for e in events]


print(f"AUTO-07p       folds {auto_folds}")
print(f"whirl HB       folds {folds('frf')}")
print(f"whirl shooting folds {folds('frf_shooting')}")
print(f"medians of {runs}: AUTO-07p {a * 1e3:.1f} ms, whirl HB {w * 1e3:.1f} ms "
      f"(ratio {a / w:.1f}), whirl shooting {sh * 1e3:.1f} ms (ratio {a / sh:.2f})")
print(f"fastest: AUTO-07p {min(ta) * 1e3:.1f} ms, whirl HB {min(tw) * 1e3:.1f} ms, "
      f"whirl shooting {min(ts) * 1e3:.1f} ms")
shutil.rmtree(work)
