// Two separate circles in one curve group: not one body (test_ns2d_gmsh.cpp, errors).
Point(1) = {0.2, 0.2, 0}; Point(2) = {0.25, 0.2, 0}; Point(3) = {0.15, 0.2, 0};
Circle(1) = {2, 1, 3}; Circle(2) = {3, 1, 2};
Point(4) = {0.5, 0.2, 0}; Point(5) = {0.55, 0.2, 0}; Point(6) = {0.45, 0.2, 0};
Circle(3) = {5, 4, 6}; Circle(4) = {6, 4, 5};
Physical Curve("walls") = {1, 2, 3, 4};
Physical Curve("first") = {1, 2};
