#include "partita/ns2d/gmsh_body.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/mesh/lumped.hpp"

namespace partita::ns2d {
namespace {

// An element edge or a line element from corner a to corner b, with the nodes between them in
// that direction (the mid-edge node of a quadratic element).
struct Edge {
  std::size_t a, b;
  std::vector<std::size_t> inner;
};

// Corners and mid-edge node of every edge of an element, gmsh node order (mesh.hpp).
std::vector<Edge> element_edges(mesh::ElementType t, const std::size_t* n) {
  using mesh::ElementType;
  switch (t) {
    case ElementType::line2:
      return {{n[0], n[1], {}}};
    case ElementType::line3:
      return {{n[0], n[1], {n[2]}}};
    case ElementType::tri3:
      return {{n[0], n[1], {}}, {n[1], n[2], {}}, {n[2], n[0], {}}};
    case ElementType::tri6:
      return {{n[0], n[1], {n[3]}}, {n[1], n[2], {n[4]}}, {n[2], n[0], {n[5]}}};
    case ElementType::quad4:
      return {{n[0], n[1], {}}, {n[1], n[2], {}}, {n[2], n[3], {}}, {n[3], n[0], {}}};
    case ElementType::quad8:
    case ElementType::quad9:
      return {
          {n[0], n[1], {n[4]}}, {n[1], n[2], {n[5]}}, {n[2], n[3], {n[6]}}, {n[3], n[0], {n[7]}}};
    default:
      return {};
  }
}

std::string node_text(const mesh::Mesh& m, std::size_t i) {
  std::ostringstream os;
  os << m.node_ids[i] << " (" << m.nodes[i][0] << ", " << m.nodes[i][1] << ")";
  return os.str();
}

}  // namespace

mesh::Mesh read_body_mesh(const GmshGeometry& g) {
  const std::string where = g.file.string();
  const bool geo = g.file.extension() == ".geo";
  if (geo && !(g.mesh_size > 0.0)) {
    throw Error(where + " is a .geo file: it needs a mesh size (m) to be meshed; give `mesh_size`");
  }
  mesh::MeshSource src{
      .file = g.file, .size = geo ? g.mesh_size : 0.0, .order = g.mesh_order, .cells = g.cells};
  mesh::Mesh m = mesh::read_mesh(src);
  if (m.dim == 3) {
    throw Error(where + " is a 3D mesh (it has volume elements; groups: " + m.group_list() +
                "); partita-fluid2d takes a 2D geometry in the plane z = 0: mesh only the "
                "surfaces and curves (gmsh -2), or remove the volumes from the .geo");
  }
  double extent = 0.0, zmax = 0.0;
  for (const auto& x : m.nodes) {
    extent = std::max({extent, std::abs(x[0]), std::abs(x[1])});
    zmax = std::max(zmax, std::abs(x[2]));
  }
  if (zmax > 1e-12 * std::max(extent, 1.0)) {
    throw Error(where + " has nodes off the plane z = 0 (|z| up to " + std::to_string(zmax) +
                " m); partita-fluid2d takes a planar geometry in z = 0");
  }
  return m;
}

std::vector<std::array<double, 2>> group_outline(const mesh::Mesh& m, const std::string& name,
                                                 const std::string& where) {
  const mesh::PhysicalGroup* gp = nullptr;
  try {
    gp = &m.group(name);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  const mesh::PhysicalGroup& g = *gp;
  const std::string what = where + ": group `" + name + "`";
  if (g.dim != 1 && g.dim != 2) {
    throw Error(what +
                " is a point group; a body is a curve group (its closed outline) or a "
                "surface group");
  }
  // Curve group: its line elements. Surface group: the edges of one element only.
  std::vector<Edge> edges;
  std::map<std::pair<std::size_t, std::size_t>, std::pair<int, Edge>> count;
  for (const auto& blk : g.blocks) {
    const auto npe = static_cast<std::size_t>(mesh::nodes_per_element(blk.type));
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      for (Edge& ed : element_edges(blk.type, &blk.connectivity[e * npe])) {
        if (g.dim == 1) {
          edges.push_back(std::move(ed));
          continue;
        }
        auto& c = count[{std::min(ed.a, ed.b), std::max(ed.a, ed.b)}];
        if (c.first++ == 0) c.second = std::move(ed);
      }
    }
  }
  for (auto& [key, c] : count)
    if (c.first == 1) edges.push_back(std::move(c.second));
  if (edges.empty()) throw Error(what + " has no line or 2D elements to make an outline from");

  std::map<std::size_t, std::vector<std::size_t>> at;  // node -> edges that end there
  for (std::size_t k = 0; k < edges.size(); ++k) {
    at[edges[k].a].push_back(k);
    at[edges[k].b].push_back(k);
  }
  std::vector<std::string> ends, branches;
  for (const auto& [n, es] : at) {
    if (es.size() == 1) ends.push_back(node_text(m, n));
    if (es.size() > 2) branches.push_back(node_text(m, n));
  }
  const std::string kind = g.dim == 1 ? "curve" : "surface's boundary";
  if (!branches.empty()) {
    throw Error(
        what + ": the " + kind + " branches (three or more elements meet) at node " +
        branches.front() +
        (branches.size() > 1 ? " and " + std::to_string(branches.size() - 1) + " more" : "") +
        "; a body's outline is one closed loop without branches");
  }
  if (!ends.empty()) {
    std::string list;
    for (std::size_t k = 0; k < std::min<std::size_t>(ends.size(), 4); ++k)
      list += (k ? ", " : "") + ends[k];
    throw Error(what + ": the " + kind + " is an open chain, not a closed loop: it ends at node" +
                (ends.size() > 1 ? "s " : " ") + list +
                "; close it (the curves of the group must join end to end into one loop)");
  }
  // Every node is on exactly two edges: the edges form disjoint loops. Walk them.
  std::vector<bool> used(edges.size(), false);
  std::vector<std::vector<std::array<double, 2>>> loops;
  for (std::size_t start = 0; start < edges.size(); ++start) {
    if (used[start]) continue;
    std::vector<std::array<double, 2>> loop;
    std::size_t k = start, from = edges[start].a;
    while (!used[k]) {
      used[k] = true;
      const Edge& ed = edges[k];
      const bool fwd = ed.a == from;
      const std::size_t to = fwd ? ed.b : ed.a;
      loop.push_back({m.nodes[from][0], m.nodes[from][1]});
      if (fwd) {
        for (std::size_t n : ed.inner) loop.push_back({m.nodes[n][0], m.nodes[n][1]});
      } else {
        for (auto it = ed.inner.rbegin(); it != ed.inner.rend(); ++it)
          loop.push_back({m.nodes[*it][0], m.nodes[*it][1]});
      }
      const auto& next = at[to];
      k = next[0] == k ? next[1] : next[0];
      from = to;
    }
    loops.push_back(std::move(loop));
  }
  if (loops.size() > 1) {
    std::string sizes;
    for (const auto& l : loops) sizes += (sizes.empty() ? "" : ", ") + std::to_string(l.size());
    throw Error(what + ": the " + kind + " forms " + std::to_string(loops.size()) +
                " closed loops (" + sizes + " nodes), a body is one: " +
                (g.dim == 1 ? "give each loop its own physical group and [[body]]"
                            : "a surface with a hole has no single outline; give each outline "
                              "as a curve group"));
  }
  return simple_polygon_ccw(std::move(loops.front()), what);
}

LagrangianPoints group_volume_points(const mesh::Mesh& m, const std::string& name,
                                     const std::string& where) {
  const mesh::PhysicalGroup* gp = nullptr;
  try {
    gp = &m.group(name);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  if (gp->dim != 2) {
    throw Error(where + ": group `" + name + "` is a " + (gp->dim == 1 ? "curve" : "point") +
                " group; volume points (force-driven, IFEM bodies) come from a surface group");
  }
  const std::vector<double> w = mesh::lumped_volumes(m, *gp);
  LagrangianPoints p;
  for (std::size_t n : gp->nodes) {  // ascending, as Model::element_nodes()
    p.x.push_back(m.nodes[n][0]);
    p.y.push_back(m.nodes[n][1]);
    p.dv.push_back(w[n]);
  }
  return p;
}

}  // namespace partita::ns2d
