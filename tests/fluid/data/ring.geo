// An annulus (a surface with a hole) as a surface group: two boundary loops, so no single
// outline for direct forcing (test_ns2d_gmsh.cpp, errors).
Point(1) = {0.2, 0.2, 0};
Point(2) = {0.25, 0.2, 0}; Point(3) = {0.15, 0.2, 0};
Point(4) = {0.22, 0.2, 0}; Point(5) = {0.18, 0.2, 0};
Circle(1) = {2, 1, 3}; Circle(2) = {3, 1, 2};
Circle(3) = {4, 1, 5}; Circle(4) = {5, 1, 4};
Curve Loop(1) = {1, 2}; Curve Loop(2) = {3, 4};
Plane Surface(1) = {1, 2};
Physical Surface("ring") = {1};
