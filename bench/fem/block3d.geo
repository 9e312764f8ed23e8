// Scaling case for bench/fem_scaling.sh (3D): a 1 m x 0.25 m x 0.25 m cantilever, clamped at
// x = 0, unstructured tetrahedra of size h (tet10 with mesh.order = 2).
DefineConstant[ h = {0.05, Name "Parameters/mesh_size"} ];
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1.0, 0.25, 0.25};
Physical Volume("block") = {1};
Physical Surface("clamp") = Surface In BoundingBox{-1e-6, -1e-6, -1e-6, 1e-6, 0.25 + 1e-6, 0.25 + 1e-6};
Physical Point("tip") = Point In BoundingBox{1 - 1e-6, -1e-6, -1e-6, 1 + 1e-6, 1e-6, 1e-6};
