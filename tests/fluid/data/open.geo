// Three sides of a square: an open chain (test_ns2d_gmsh.cpp, errors).
Point(1) = {0.1, 0.1, 0}; Point(2) = {0.2, 0.1, 0}; Point(3) = {0.2, 0.2, 0}; Point(4) = {0.1, 0.2, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4};
Physical Curve("cup") = {1, 2, 3};
