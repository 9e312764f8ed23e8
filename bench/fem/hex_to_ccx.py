#!/usr/bin/env python3
"""Write a CalculiX deck (C3D20 or C3D27-free: hex20 only) from a gmsh MSH 2.2 ASCII mesh of
hexahedra, for bench/solid3d_vs_calculix.sh.

    hex_to_ccx.py MESH.msh DECK.inp cube --law neo-hooke|mooney-rivlin [--tight]
    hex_to_ccx.py MESH.msh DECK.inp cantilever [--tight]

cube: bench/fem/hexcube.geo, the unit cube between bonded platens: `bottom` held in x, y, z;
  `top` held in x, y and moved by u_z = -0.2 m (20 % compression). Split laws as
  *HYPERELASTIC (CalculiX's NEO HOOKE and MOONEY-RIVLIN are W = C10 (I1bar - 3)
  [+ C01 (I2bar - 3)] + (J - 1)^2 / D1): neo-Hooke C10 = 0.4e6 Pa, Mooney-Rivlin C10 = 0.3e6,
  C01 = 0.1e6 Pa, both D1 = 2e-7 1/Pa (K = 10 MPa). Prints the total reaction on `top`.
cantilever: cases/cantilever_3d/beam_hex.geo, clamped on `clamp`, St. Venant-Kirchhoff with
  NLGEOM (*ELASTIC, E = 1e6 Pa, nu = 0.3), a uniform shear traction of -2.5 Pa in y on `tip` as
  the consistent nodal forces of the flat rectangular quad8 facets (corners -A t / 12, mid-edge
  nodes A t / 3, the same that partita-solid integrates); prints U at point A = (1, .05, .05).
gmsh's hex20 node order is turned into CalculiX's (Abaqus') C3D20 order: corners as gmsh, then
the edges 12 23 34 41 56 67 78 85 15 26 37 48 (1-based).
"""
import argparse
from collections import defaultdict

ap = argparse.ArgumentParser()
ap.add_argument("mesh")
ap.add_argument("deck")
ap.add_argument("kind", choices=["cube", "cantilever"])
ap.add_argument("--law", default="neo-hooke", choices=["neo-hooke", "mooney-rivlin"])
ap.add_argument("--tight", action="store_true",
                help="*CONTROLS residual and correction 1e-9 (CalculiX defaults 5e-3, 1e-2)")
a = ap.parse_args()

lines = open(a.mesh).read().split("\n")
i = 0
names, nodes, elems = {}, {}, defaultdict(list)  # elems[(dim, phys)] = [(type, [nodes])]
while i < len(lines):
    t = lines[i].strip()
    if t == "$MeshFormat" and not lines[i + 1].startswith("2.2"):
        raise SystemExit("hex_to_ccx: need MSH 2.2 ASCII (gmsh -format msh22)")
    if t == "$PhysicalNames":
        n = int(lines[i + 1])
        for l in lines[i + 2:i + 2 + n]:
            d, tag, name = l.split(maxsplit=2)
            names[(int(d), int(tag))] = name.strip('"')
        i += n + 2
    elif t == "$Nodes":
        n = int(lines[i + 1])
        for l in lines[i + 2:i + 2 + n]:
            v = l.split()
            nodes[int(v[0])] = tuple(float(x) for x in v[1:4])
        i += n + 2
    elif t == "$Elements":
        n = int(lines[i + 1])
        dims = {5: 3, 17: 3, 12: 3, 3: 2, 16: 2, 10: 2, 15: 0, 1: 1, 8: 1}
        for l in lines[i + 2:i + 2 + n]:
            v = [int(x) for x in l.split()]
            et, nt = v[1], v[2]
            elems[(dims.get(et, -1), v[3])].append((et, v[3 + nt:]))
        i += n + 2
    else:
        i += 1
group = {name: elems[key] for key, name in names.items()}
vol = [e for e in group["cube" if a.kind == "cube" else "beam"] if e[0] == 17]
if not vol:
    raise SystemExit("hex_to_ccx: no 20-node hexahedra (gmsh -3 -order 2 -setnumber "
                     "Mesh.SecondOrderIncomplete 1 with a structured .geo)")
perm = list(range(8)) + [8, 11, 13, 9, 16, 18, 19, 17, 10, 12, 14, 15]
used = sorted({n for _, c in vol for n in c})

def nset(name):
    return sorted({n for _, c in group[name] for n in c})

with open(a.deck, "w") as f:
    f.write(f"*HEADING\n{a.kind}, written by bench/fem/hex_to_ccx.py\n*NODE, NSET=NALL\n")
    for n in used:
        x = nodes[n]
        f.write(f"{n}, {x[0]:.15g}, {x[1]:.15g}, {x[2]:.15g}\n")  # CalculiX reads 20-character fields
    f.write("*ELEMENT, TYPE=C3D20, ELSET=EALL\n")
    for k, (_, c) in enumerate(vol, 1):
        c = [c[j] for j in perm]
        f.write(f"{k}, " + ", ".join(map(str, c[:15])) + ",\n" + ", ".join(map(str, c[15:])) + "\n")
    def write_set(name, ids):
        f.write(f"*NSET, NSET={name.upper()}\n")
        for j in range(0, len(ids), 10):
            f.write(", ".join(map(str, ids[j:j + 10])) + "\n")
    if a.kind == "cube":
        write_set("bottom", nset("bottom"))
        write_set("top", nset("top"))
        f.write("*MATERIAL, NAME=RUBBER\n")
        if a.law == "neo-hooke":
            f.write("*HYPERELASTIC, NEO HOOKE\n0.4E6, 2.E-7\n")
        else:
            f.write("*HYPERELASTIC, MOONEY-RIVLIN\n0.3E6, 0.1E6, 2.E-7\n")
        f.write("*SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n")
        f.write("*BOUNDARY\nBOTTOM, 1, 3, 0.\nTOP, 1, 2, 0.\nTOP, 3, 3, -0.2\n")
        f.write("*STEP, NLGEOM, INC=1000\n*STATIC\n0.25, 1.\n")
    else:
        write_set("clamp", nset("clamp"))
        a_node = min(used, key=lambda n: sum((p - q) ** 2 for p, q in zip(nodes[n], (1.0, 0.05, 0.05))))
        write_set("a", [a_node])
        force = defaultdict(float)
        for et, c in group["tip"]:
            if et != 16:
                raise SystemExit("hex_to_ccx: the tip facets are not quad8")
            xs = [nodes[n] for n in c[:4]]
            dy = max(p[1] for p in xs) - min(p[1] for p in xs)
            dz = max(p[2] for p in xs) - min(p[2] for p in xs)
            area = dy * dz
            for j, n in enumerate(c):
                force[n] += -2.5 * area * (-1.0 / 12.0 if j < 4 else 1.0 / 3.0)
        f.write("*MATERIAL, NAME=SVK\n*ELASTIC\n1.E6, 0.3\n")
        f.write("*SOLID SECTION, ELSET=EALL, MATERIAL=SVK\n")
        f.write("*BOUNDARY\nCLAMP, 1, 3, 0.\n")
        f.write("*STEP, NLGEOM, INC=1000\n*STATIC\n1., 1.\n*CLOAD\n")
        for n in sorted(force):
            f.write(f"{n}, 2, {force[n]:.13e}\n")
    if a.tight:
        f.write("*CONTROLS, PARAMETERS=FIELD\n1.E-9, 1.E-9\n")
        f.write("*CONTROLS, PARAMETERS=TIME INCREMENTATION\n4, 20, 9, 40, 20, 4\n")
    if a.kind == "cube":
        f.write("*NODE PRINT, NSET=TOP, TOTALS=ONLY\nRF\n*END STEP\n")
    else:
        f.write("*NODE PRINT, NSET=A\nU\n*END STEP\n")
print(f"{len(used)} nodes, {len(vol)} C3D20")
