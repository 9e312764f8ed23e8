// Turek-Hron flag for the CSM tests (Turek & Hron 2006, doi:10.1007/3-540-34596-5_15): the
// 0.35 m x 0.02 m elastic bar, y in [0.19, 0.21], from the cylinder (centre (0.2, 0.2), radius
// 0.05) to x = 0.6. It is clamped where it meets the cylinder: along the circular arc from
// (0.24899, 0.19) through (0.25, 0.2) to (0.24899, 0.21), as in the benchmark geometry (a
// straight clamp at x = 0.24899 lengthens the mid-line by 1 mm and the tip deflection by
// about 0.3 %). Point 3 is the benchmark's point A = (0.6, 0.2), the middle of the trailing
// edge, so the mesh has a node there.
//
// Mesh: structured (transfinite) quadrilaterals of size h, at least 2 across the thickness.
// partita-solid passes the case file's mesh.size as the ONELAB parameter below.
DefineConstant[ h = {0.005, Name "Parameters/mesh_size"} ];
x0 = 0.2 + Sqrt(0.05^2 - 0.01^2);  // 0.2489898: where the flag edges meet the circle
x1 = 0.6; y0 = 0.19; y1 = 0.21;
nx = Ceil((x1 - x0) / h);
nh = Ceil(0.5 * (y1 - y0) / h);  // elements on each half of the thickness

Point(1) = {x0, y0, 0};
Point(2) = {x1, y0, 0};
Point(3) = {x1, 0.2, 0};
Point(4) = {x1, y1, 0};
Point(5) = {x0, y1, 0};
Point(6) = {0.25, 0.2, 0};
Point(7) = {0.2, 0.2, 0};  // cylinder centre, for the arcs
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Circle(5) = {5, 7, 6};
Circle(6) = {6, 7, 1};
Curve Loop(1) = {1, 2, 3, 4, 5, 6};
Plane Surface(1) = {1};
Transfinite Curve{1, 4} = nx + 1;
Transfinite Curve{2, 3, 5, 6} = nh + 1;
Transfinite Surface{1} = {1, 2, 4, 5};
Recombine Surface{1};

Physical Surface("flag") = {1};
Physical Curve("clamp") = {5, 6};
Physical Curve("interface") = {1, 2, 3, 4};
Physical Point("A") = {3};
