// The cantilever of beam.geo (L = 1 m along x, b x b = 0.1 m x 0.1 m, clamped on x = 0, loaded
// on x = L) as structured hexahedra: a line along y extruded along z into a square of m x m
// quadrangles, extruded along x in n layers (Recombine: hexahedra, not prisms). m is even, so
// point A = (L, b/2, b/2) is a node. With cells = "quad": hex8 (order 1), hex20 (order 2,
// second_order = "incomplete") or hex27 (order 2).
DefineConstant[ h = {0.05, Name "Parameters/mesh_size"} ];
L = 1.0; b = 0.1;
m = 2 * Ceil(0.5 * b / h);  // divisions per side of the cross-section
n = Ceil(L / h);            // layers along the length
Point(1) = {0, 0, 0};
l[] = Extrude {0, b, 0} { Point{1}; Layers{m}; };
s[] = Extrude {0, 0, b} { Line{l[1]}; Layers{m}; Recombine; };
v[] = Extrude {L, 0, 0} { Surface{s[1]}; Layers{n}; Recombine; };
Physical Volume("beam") = {v[1]};
Physical Surface("clamp") = {s[1]};
Physical Surface("tip") = {v[0]};
