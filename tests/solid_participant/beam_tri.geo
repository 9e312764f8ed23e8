// beam.geo without Recombine: the same cantilever meshed with triangles (tri6 at order 2).
DefineConstant[ h = {0.05, Name "Parameters/mesh_size"} ];
L = 1.0; t = 0.1;
Point(1) = {0, 0, 0}; Point(2) = {L, 0, 0}; Point(3) = {L, t, 0}; Point(4) = {0, t, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = Ceil(L / h) + 1;
Transfinite Curve{2, 4} = Ceil(t / h) + 1;
Transfinite Surface{1} = {1, 2, 3, 4};
Physical Surface("beam") = {1};
Physical Curve("clamp") = {4};
Physical Curve("interface") = {3};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Point("tip") = {3};
