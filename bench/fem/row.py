#!/usr/bin/env python3
"""One Markdown row of bench/csm1_vs_calculix.sh from the per-run timings.

    row.py LABEL H ELEMENTS DOFS ITERATIONS UX UY TIMES_FILE

TIMES_FILE: one line per run, `wall user sys maxrss_kB` (GNU time -f '%e %U %S %M').
Errors are u/u_ref - 1 against Turek & Hron level 5+1 (ux -7.18767e-3, uy -66.1023e-3 m).
"""
import statistics
import sys

label, h, elements, dofs, iterations, ux, uy, times = sys.argv[1:9]
REF_UX, REF_UY = -7.18767e-3, -66.1023e-3
rows = [list(map(float, l.split())) for l in open(times) if l.strip()]
wall = [r[0] for r in rows]
cpu = [r[1] + r[2] for r in rows]
rss = max(r[3] for r in rows) / 1024.0
ux, uy = float(ux), float(uy)
print(f"| {label} | {h} | {elements} | {dofs} | {iterations} | {ux * 1e3:.5f} | "
      f"{(ux / REF_UX - 1) * 100:+.3f} % | {uy * 1e3:.4f} | {(uy / REF_UY - 1) * 100:+.3f} % | "
      f"{statistics.median(wall):.2f} ({min(wall):.2f}-{max(wall):.2f}) | "
      f"{statistics.median(cpu):.2f} | {rss:.0f} |")
