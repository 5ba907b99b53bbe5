#!/usr/bin/env python3
"""Draw docs/figures/nlink_cost.svg from docs/figures/nlink_cost.csv (the
table of docs/performance.md): log-scale cost against the number of links.
Standard library only."""

import csv
import math
import os
import sys

root = os.path.join(os.path.dirname(__file__), "..")
rows = list(csv.DictReader(open(os.path.join(root, "docs/figures/nlink_cost.csv"))))
series = [
    ("derivation (s)", "derivation_s", "#1f77b4"),
    ("forcing operations / 1000", "forcing_ops", "#ff7f0e", 1e-3),
    ("generated evaluation (µs)", "evaluation_us", "#2ca02c"),
    ("reference M and forcing (ms)", "reference_us", "#d62728", 1e-3),
    ("20 s forward (s)", "forward_20s_ms", "#9467bd", 1e-3),
]
W, H, L, R, T, B = 720, 440, 70, 250, 40, 50
lo, hi = -2.0, 3.0  # log10 range
def x(n): return L + (n - 1) / 4 * (W - L - R)
def y(v): return T + (hi - math.log10(v)) / (hi - lo) * (H - T - B)
out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
       '<rect width="100%" height="100%" fill="white"/>',
       f'<text x="{W/2}" y="20" text-anchor="middle" font-size="15">Cost of the N-link fish against N (log scale)</text>']
for e in range(int(lo), int(hi) + 1):
    out.append(f'<line x1="{L}" x2="{W-R}" y1="{y(10**e)}" y2="{y(10**e)}" stroke="#ddd"/>')
    out.append(f'<text x="{L-8}" y="{y(10**e)+4}" text-anchor="end">1e{e}</text>')
for n in range(1, 6):
    out.append(f'<text x="{x(n)}" y="{H-B+18}" text-anchor="middle">{n}</text>')
out.append(f'<text x="{(L+W-R)/2}" y="{H-12}" text-anchor="middle">tail links N</text>')
for k, s in enumerate(series):
    label, col, color = s[0], s[1], s[2]
    scale = s[3] if len(s) > 3 else 1.0
    pts = [(x(int(r["N"])), y(float(r[col]) * scale)) for r in rows]
    out.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' % (color, " ".join(f"{a:.1f},{b:.1f}" for a, b in pts)))
    for a, b in pts:
        out.append(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="3" fill="{color}"/>')
    ly = T + 20 + 22 * k
    out.append(f'<line x1="{W-R+15}" x2="{W-R+40}" y1="{ly}" y2="{ly}" stroke="{color}" stroke-width="2"/>')
    out.append(f'<text x="{W-R+46}" y="{ly+4}">{label}</text>')
out.append("</svg>")
open(os.path.join(root, "docs/figures/nlink_cost.svg"), "w").write("\n".join(out) + "\n")
print("wrote docs/figures/nlink_cost.svg", file=sys.stderr)
