// Scaling case for bench/fem_scaling.sh (2D): a 1 m x 0.25 m cantilever, clamped at x = 0,
// structured (transfinite) quadrilaterals of size h (quad9 with mesh.order = 2).
// partita-solid passes mesh.size as the ONELAB parameter below.
DefineConstant[ h = {0.01, Name "Parameters/mesh_size"} ];
L = 1.0; H = 0.25;
nx = Ceil(L / h); ny = Ceil(H / h);
Point(1) = {0, 0, 0};
Point(2) = {L, 0, 0};
Point(3) = {L, H, 0};
Point(4) = {0, H, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = nx + 1;
Transfinite Curve{2, 4} = ny + 1;
Transfinite Surface{1};
Recombine Surface{1};
Physical Surface("block") = {1};
Physical Curve("clamp") = {4};
Physical Point("tip") = {2};
