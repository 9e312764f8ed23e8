// A circle of radius 0.05 m about (0.2, 0.2) as a curve group `wall` (four arcs), and the disc
// inside as a surface group `disc`: test_ns2d_gmsh.cpp compares it with the analytic circle.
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
Physical Curve("wall") = {1, 2, 3, 4};
Physical Surface("disc") = {1};
