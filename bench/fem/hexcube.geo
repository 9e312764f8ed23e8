// Bench case for bench/solid3d_vs_calculix.sh: the unit cube (m) as transfinite hexahedra, n
// divisions per side (n = Round(1 / h)), between two bonded platens: `bottom` (z = 0, held)
// and `top` (z = 1, pushed down with its x and y held).
DefineConstant[ h = {0.125, Name "Parameters/mesh_size"} ];
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Transfinite Curve{:} = Round(1 / h) + 1;
Transfinite Surface{:};
Recombine Surface{:};
Transfinite Volume{1};
e = 1e-6;
Physical Volume("cube") = {1};
Physical Surface("bottom") = Surface In BoundingBox{-e, -e, -e, 1 + e, 1 + e, e};
Physical Surface("top") = Surface In BoundingBox{-e, -e, 1 - e, 1 + e, 1 + e, 1 + e};
Physical Point("corner") = Point In BoundingBox{1 - e, 1 - e, 1 - e, 1 + e, 1 + e, 1 + e};
