#!/usr/bin/env python3
"""The table of docs/convergence.md from a finished (or partial) run of
`slosh study studies/convergence.toml --out DIR` (or studies/convergence_wendland.toml):
python3 scripts/convergence_table.py DIR"""
import glob, re, sys

out = sys.argv[1] if len(sys.argv) > 1 else "convergence"
rows = {}
for path in glob.glob(f"{out}/groups/*/runs/omega_*.toml"):
    group = path.split("/")[-3]
    walls = re.search(r"sph.walls=(\w+)", group).group(1)
    model = walls
    if "sph.kernel=wendland-c2" in group:
        model += ", Wendland C2 h = %s dp" % re.search(r"smoothing_ratio=([0-9.]+)", group).group(1)
    model += " + δ = 0.1" if "sph.density_diffusion=0.1" in group else ""
    dp = float(re.search(r"particle_spacing=([0-9.]+)", group).group(1))
    text = open(path).read()
    value = lambda key: float(re.search(rf"^{key} = ([-0-9.e]+)", text, re.M).group(1))
    rows[(model, value("omega"), dp)] = (value("amplitude_nm"), value("phase_lag_deg"), value("wall_seconds"))

cell = lambda r: f"{r[0]:.3f} N·m, {r[1]:.1f}° ({r[2]:.0f} s)" if r else "not run"
change = lambda a, b: f"{(b[0] / a[0] - 1) * 100:+.1f}%, {b[1] - a[1]:+.1f}°" if a and b else "–"
print("| model | ω (rad/s) | dp = 2.8 mm | dp = 2.0 mm | dp = 1.4 mm | 2.8 → 2.0 | 2.0 → 1.4 |")
print("|---|---|---|---|---|---|---|")
for model in sorted({key[0] for key in rows}, key=lambda m: (len(m), m)):
    for omega in [2.65, 4.34, 4.87]:
        a, b, c = (rows.get((model, omega, dp)) for dp in (0.0028, 0.002, 0.0014))
        print(f"| {model} | {omega} | {cell(a)} | {cell(b)} | {cell(c)} | {change(a, b)} | {change(b, c)} |")
