#!/usr/bin/env python3
"""Write a CalculiX deck for Turek-Hron CSM1 from a gmsh .inp export of cases/turek_hron_csm1/flag.geo.

    gmsh_to_ccx.py MESH.inp DECK.inp [--type CPE8] [--increment 1.0]

The gmsh export (gmsh -2 -order 2 -setnumber Mesh.SecondOrderIncomplete 1
-setnumber Mesh.SaveGroupsOfNodes 1 -format inp) holds the 8-node quads as CPS8 in the
element set of the plane surface, and node sets named after the physical groups (flag, clamp,
A). The deck keeps the nodes, the quads (as CPE8: plane strain; or CPE8R), and the node sets
`clamp` (both arcs on the cylinder, the same nodes partita-solid clamps) and `A`.
Material: E = 1.4e6 Pa, nu = 0.4 (mu = 0.5e6), rho = 1000; with NLGEOM CalculiX's *ELASTIC is
St. Venant-Kirchhoff (2nd Piola-Kirchhoff stress linear in the Green-Lagrange strain).
Gravity (0, -2) m/s^2 as *DLOAD GRAV. Thickness 1 (plane strain per unit depth).
"""
import argparse
import re

ap = argparse.ArgumentParser()
ap.add_argument("mesh")
ap.add_argument("deck")
ap.add_argument("--type", default="CPE8", choices=["CPE8", "CPE8R"])
ap.add_argument("--increment", type=float, default=1.0,
                help="first increment of the static step (fraction of the load)")
ap.add_argument("--tight", action="store_true",
                help="tight Newton tolerances (*CONTROLS): residual and correction 1e-9 of the "
                     "average force and of the displacement increment, instead of CalculiX's "
                     "defaults 5e-3 and 1e-2")
a = ap.parse_args()

blocks = []  # (header line, [data lines])
for line in open(a.mesh):
    line = line.rstrip("\n")
    if line.startswith("**"):
        continue
    if line.startswith("*"):
        blocks.append((line, []))
    elif blocks and line.strip():
        blocks[-1][1].append(line)

def kw(h):
    return h.split(",")[0].strip().upper()

def opt(h, name):
    m = re.search(name + r"\s*=\s*([^,\s]+)", h, re.I)
    return m.group(1) if m else None

nodes = next(d for h, d in blocks if kw(h) == "*NODE")
quads = [l for h, d in blocks if kw(h) == "*ELEMENT" and opt(h, "type").upper() in ("CPS8", "CPE8", "CAX8") for l in d]
nsets = {opt(h, "NSET").lower(): d for h, d in blocks if kw(h) == "*NSET"}
for need in ("clamp", "a"):
    if need not in nsets:
        raise SystemExit(f"gmsh_to_ccx: node set `{need}` missing (have {sorted(nsets)}); "
                         "export with -setnumber Mesh.SaveGroupsOfNodes 1")
if not quads:
    raise SystemExit("gmsh_to_ccx: no 8-node quads in the mesh (use -order 2 and "
                     "Mesh.SecondOrderIncomplete 1)")

# Drop nodes not used by the quads (gmsh exports all nodes, e.g. the arc centre point).
used = set()
for l in quads:
    used.update(int(t) for t in l.split(",")[1:] if t.strip())
with open(a.deck, "w") as f:
    f.write("*HEADING\nTurek-Hron CSM1, written by bench/fem/gmsh_to_ccx.py\n")
    f.write("*NODE, NSET=NALL\n")
    for l in nodes:
        if int(l.split(",")[0]) in used:
            f.write(l + "\n")
    f.write(f"*ELEMENT, TYPE={a.type}, ELSET=EFLAG\n")
    f.write("\n".join(quads) + "\n")
    for name in ("clamp", "a"):
        f.write(f"*NSET, NSET={name.upper()}\n" + "\n".join(nsets[name]) + "\n")
    f.write("*MATERIAL, NAME=SVK\n*ELASTIC\n1.4E6, 0.4\n*DENSITY\n1000.\n")
    f.write("*SOLID SECTION, ELSET=EFLAG, MATERIAL=SVK\n1.\n")
    f.write("*BOUNDARY\nCLAMP, 1, 2, 0.\n")
    f.write("*STEP, NLGEOM, INC=1000\n*STATIC\n%g, 1.\n" % a.increment)
    if a.tight:
        # FIELD: R_alpha^n, C_alpha^n (defaults 0.005, 0.01); TIME INCREMENTATION: I_0, I_R,
        # I_P, I_C, I_L, I_G (defaults 4, 8, 9, 16, 10, 4): allow more iterations before the
        # increment is judged slow or divergent.
        f.write("*CONTROLS, PARAMETERS=FIELD\n1.E-9, 1.E-9\n")
        f.write("*CONTROLS, PARAMETERS=TIME INCREMENTATION\n4, 20, 9, 40, 20, 4\n")
    f.write("*DLOAD\nEFLAG, GRAV, 2., 0., -1., 0.\n")
    f.write("*NODE PRINT, NSET=A\nU\n*END STEP\n")
print(f"{len(used)} nodes, {len(quads)} {a.type} elements")
