// A disk of radius 0.05 m about (0.2, 0.2) as the surface group `disk`: both partita-fluid2d
// (shape = "gmsh", coupling = "force") and partita-solid (IFEM) mesh it with the same size, so
// both declare the same nodes (ascending) with the same HRZ areas. case_ifem_disk.toml.
// The element size is the readers' mesh size (Mesh.MeshSizeMax): 0.01 m gives 123 nodes; from
// about 0.02 m up gmsh's minimum points per circle govern (74 nodes for 0.02 to 0.05 m).
cx = 0.2; cy = 0.2; r = 0.05;
Point(1) = {cx, cy, 0};
Point(2) = {cx + r, cy, 0};
Point(3) = {cx, cy + r, 0};
Point(4) = {cx - r, cy, 0};
Point(5) = {cx, cy - r, 0};
Circle(1) = {2, 1, 3};
Circle(2) = {3, 1, 4};
Circle(3) = {4, 1, 5};
Circle(4) = {5, 1, 2};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Physical Surface("disk") = {1};
