// The Turek-Hron body (cylinder with the flag behind it) as one closed curve group, for
// case_gmsh.toml: the same outline as `shape = "cylinder_flag"` in case.toml, drawn by gmsh.
// Turek & Hron 2006: centre (0.2, 0.2) m, radius 0.05 m, flag to x = 0.6 m, 0.02 m thick.
// partita-fluid2d meshes it with `mesh_size` (gmsh option Mesh.MeshSizeMax) and chains the
// line elements of the group `body` into one loop.
cx = 0.2; cy = 0.2; r = 0.05; t = 0.02; xe = 0.6;
xr = cx + Sqrt(r * r - (t / 2) ^ 2);  // where the flag's edges meet the circle
Point(1) = {cx, cy, 0};               // centre of the arcs
Point(2) = {xr, cy + t / 2, 0};
Point(3) = {cx - r, cy, 0};
Point(4) = {xr, cy - t / 2, 0};
Point(5) = {xe, cy - t / 2, 0};
Point(6) = {xe, cy + t / 2, 0};
Circle(1) = {2, 1, 3};  // gmsh arcs span less than pi: two of them
Circle(2) = {3, 1, 4};
Line(3) = {4, 5};
Line(4) = {5, 6};
Line(5) = {6, 2};
Physical Curve("body") = {1, 2, 3, 4, 5};
