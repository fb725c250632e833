#!/usr/bin/env python3
"""What Lobovsky sensor 1's RMS error is made of (docs/fidelity.md, "What sensor 1's error is made
of"), from finished `slosh validate --case lobovsky [--refine K] [model flags] --out DIR` runs:

    python3 scripts/lobovsky_windows.py DIR [DIR ...]

For each folder: when the simulated sensor 1 first reads 1 ρgH (the impact, against the data's
first point above it), each stretch's share of the mean square error, and the mean pressure of
sensors 1, 3 and 4 over windows after the impact, next to the data's mean over the same windows.
A window mean does not depend on the phase of the acoustic ringing that the RMS samples."""
import csv, os, sys

DATA = os.path.join(os.path.dirname(__file__), "..", "validation", "pysph-dambreak")
SENSORS = {1: "lobovsky_2014_H300_sensor1_z3mm.csv", 3: "lobovsky_2014_H300_sensor3_z30mm.csv",
           4: "lobovsky_2014_H300_sensor4_z80mm.csv"}
# Stretches of t √(g/H): before the impact, the rise (the data rise from 0 to 2.8 ρgH at
# 2.43-2.45), the first decay, the rest.
STRETCHES = [(0.0, 2.3), (2.3, 2.7), (2.7, 3.2), (3.2, 7.1)]
WINDOWS = [(2.7, 3.5), (3.5, 4.5), (4.5, 5.5), (5.5, 7.0)]


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))[1:]
    return [(float(t), float(p)) for t, p in rows]


def interpolate(curve, t):
    """Linear interpolation of a (time, value) list at t, as `validate::rms_error` does."""
    lo, hi = 0, len(curve) - 1
    if t <= curve[0][0]:
        return curve[0][1]
    if t >= curve[-1][0]:
        return curve[-1][1]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if curve[mid][0] <= t:
            lo = mid
        else:
            hi = mid
    (t0, p0), (t1, p1) = curve[lo], curve[hi]
    return p0 + (t - t0) / (t1 - t0) * (p1 - p0)


def window_mean(curve, a, b):
    values = [p for t, p in curve if a <= t < b]
    return sum(values) / len(values) if values else float("nan")


def first_above(curve, level):
    return next((t for t, p in curve if p > level), float("nan"))


data = {k: read(os.path.join(DATA, name)) for k, name in SENSORS.items()}
print("| run | impact at (data %.3f) | RMS | " % first_above(data[1], 1.0)
      + " | ".join(f"share {a}-{b}" for a, b in STRETCHES) + " | "
      + " | ".join(f"sensor {k} mean {a}-{b}" for k in SENSORS for a, b in WINDOWS) + " |")
print("|---" * (3 + len(STRETCHES) + len(SENSORS) * len(WINDOWS)) + "|")
print("| data | | | " + " | ".join("" for _ in STRETCHES) + " | "
      + " | ".join(f"{window_mean(data[k], a, b):.3f}" for k in SENSORS for a, b in WINDOWS) + " |")
for folder in sys.argv[1:]:
    sim = {k: read(os.path.join(folder, f"lobovsky_sensor{k}.csv")) for k in SENSORS}
    t_end = sim[1][-1][0]
    points = [(t, p) for t, p in data[1] if t <= t_end]
    errors = [(t, interpolate(sim[1], t) - p) for t, p in points]
    mean_square = sum(e * e for _, e in errors) / len(errors)
    shares = [sum(e * e for t, e in errors if a <= t < b) / len(errors) / mean_square
              for a, b in STRETCHES]
    print(f"| {folder} | {first_above(sim[1], 1.0):.3f} | {mean_square ** 0.5:.3f} | "
          + " | ".join(f"{s:.2f}" for s in shares) + " | "
          + " | ".join(f"{window_mean(sim[k], a, b):.3f}" for k in SENSORS for a, b in WINDOWS)
          + " |")
