// Cantilever block for cases/cantilever_3d: length L = 1 m along x, square cross-section
// b x b = 0.1 m x 0.1 m, clamped on the face x = 0, loaded on the face x = L. Structured tets:
// the cross-section is four transfinite squares around its centre (so the centre line is a
// row of mesh nodes and point A = (L, b/2, b/2) is a node), each split into triangles and
// extruded along x in layers (every prism cut into three tetrahedra); tet10 with order = 2.
// Elements: ceil(b/2 / h) per half side, ceil(L / h) layers.
DefineConstant[ h = {0.05, Name "Parameters/mesh_size"} ];
L = 1.0; b = 0.1;
m = Ceil(0.5 * b / h);  // divisions per half side of the cross-section
n = Ceil(L / h);        // layers along the length
For j In {0:2}
  For i In {0:2}
    Point(1 + i + 3 * j) = {0, i * b / 2, j * b / 2};
  EndFor
EndFor
// Lines along y (rows j) and along z (columns i) between the 3 x 3 points.
For j In {0:2}
  For i In {0:1}
    Line(1 + i + 2 * j) = {1 + i + 3 * j, 2 + i + 3 * j};
  EndFor
EndFor
For i In {0:2}
  For j In {0:1}
    Line(7 + j + 2 * i) = {1 + i + 3 * j, 4 + i + 3 * j};
  EndFor
EndFor
s = 0;
For j In {0:1}
  For i In {0:1}
    s += 1;
    Curve Loop(s) = {1 + i + 2 * j, 7 + j + 2 * (i + 1), -(1 + i + 2 * (j + 1)), -(7 + j + 2 * i)};
    Plane Surface(s) = {s};
  EndFor
EndFor
Transfinite Curve{1:12} = m + 1;
Transfinite Surface{1:4};
out[] = Extrude {L, 0, 0} { Surface{1:4}; Layers{n}; };
Physical Volume("beam") = {out[1], out[7], out[13], out[19]};
Physical Surface("clamp") = {1:4};
Physical Surface("tip") = {out[0], out[6], out[12], out[18]};
Physical Point("A") = Point In BoundingBox{L - 1e-9, b/2 - 1e-9, b/2 - 1e-9, L + 1e-9, b/2 + 1e-9, b/2 + 1e-9};
