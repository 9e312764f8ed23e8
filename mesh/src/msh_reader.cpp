// The own reader of ASCII gmsh meshes, MSH 4.1 and 2.2 (gmsh reference manual, "MSH file
// format"), so that a run from a .msh file needs no gmsh. Only what read_mesh uses is read:
// nodes, elements and physical groups; other sections are skipped. Binary files and other
// versions are left to gmsh (read_msh_ascii returns false).
#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/mesh/mesh.hpp"
#include "raw_mesh.hpp"

namespace partita::mesh {

namespace {

struct Reader {
  std::ifstream in;
  std::string file;
  template <class T>
  T next(const char* what) {
    T v{};
    if (!(in >> v)) throw Error(file + ": cannot read " + what + " (truncated or not a .msh file)");
    return v;
  }
  void expect_end(const std::string& section) {
    std::string tok;
    while (in >> tok && tok != "$End" + section) {
    }
    if (tok != "$End" + section) throw Error(file + ": $" + section + " has no $End" + section);
  }
};

using Key = std::pair<int, int>;  // (dimension, tag)

void read_physical_names(Reader& r, std::map<Key, std::string>& names) {
  const int n = r.next<int>("the number of physical names");
  std::string line;
  std::getline(r.in, line);
  for (int i = 0; i < n; ++i) {
    std::getline(r.in, line);
    std::istringstream ls(line);
    int dim = 0, tag = 0;
    ls >> dim >> tag;
    std::string rest;
    std::getline(ls, rest);
    const auto a = rest.find('"'), b = rest.rfind('"');
    names[{dim, tag}] = a != std::string::npos && b > a ? rest.substr(a + 1, b - a - 1) : "";
  }
  r.expect_end("PhysicalNames");
}

// MSH 4.1 $Entities: the physical tags of every entity.
void read_entities(Reader& r, std::map<Key, std::vector<int>>& physicals) {
  int count[4];
  for (int& c : count) c = r.next<int>("the entity counts");
  for (int dim = 0; dim < 4; ++dim) {
    for (int i = 0; i < count[dim]; ++i) {
      const int tag = r.next<int>("an entity tag");
      for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) r.next<double>("an entity's bounding box");
      const int np = r.next<int>("the number of physical tags");
      auto& p = physicals[{dim, tag}];
      for (int k = 0; k < np; ++k) p.push_back(r.next<int>("a physical tag"));
      if (dim > 0) {
        const int nb = r.next<int>("the number of bounding entities");
        for (int k = 0; k < nb; ++k) r.next<int>("a bounding entity");
      }
    }
  }
  r.expect_end("Entities");
}

}  // namespace

bool read_msh_ascii(const std::string& file, RawMesh& out, std::string& reason) {
  Reader r{std::ifstream(file), file};
  if (!r.in) throw Error("cannot open the mesh file " + file);
  std::string tok;
  if (!(r.in >> tok) || tok != "$MeshFormat") {
    reason = "no $MeshFormat at the start";
    return false;
  }
  std::string version;
  int binary = 0, size = 0;
  r.in >> version >> binary >> size;
  if (binary != 0 || (version != "4.1" && version != "2.2")) {
    reason = "MSH " + version + (binary ? " binary" : " ASCII");
    return false;
  }
  const bool v4 = version == "4.1";
  r.expect_end("MeshFormat");

  std::map<Key, std::string> names;
  std::map<Key, std::vector<int>> entity_physicals;  // 4.1
  // Element blocks in file order with the physical group keys they belong to.
  std::vector<std::pair<std::vector<Key>, RawBlock>> blocks;
  std::vector<std::pair<Key, RawBlock>> blocks2;  // 2.2: one block per (group, run of a type)
  while (r.in >> tok) {
    if (tok == "$PhysicalNames") {
      read_physical_names(r, names);
    } else if (tok == "$Entities" && v4) {
      read_entities(r, entity_physicals);
    } else if (tok == "$Nodes" && v4) {
      const auto nblocks = r.next<std::size_t>("the number of node blocks");
      const auto nnodes = r.next<std::size_t>("the number of nodes");
      r.next<std::size_t>("the smallest node tag");
      r.next<std::size_t>("the largest node tag");
      out.node_tags.reserve(nnodes);
      out.coords.reserve(3 * nnodes);
      for (std::size_t b = 0; b < nblocks; ++b) {
        const int dim = r.next<int>("a node block's entity dimension");
        r.next<int>("a node block's entity tag");
        const int parametric = r.next<int>("a node block's parametric flag");
        const auto n = r.next<std::size_t>("a node block's size");
        const std::size_t first = out.node_tags.size();
        for (std::size_t i = 0; i < n; ++i) out.node_tags.push_back(r.next<std::size_t>("a node tag"));
        for (std::size_t i = 0; i < n; ++i) {
          for (int k = 0; k < 3; ++k) out.coords.push_back(r.next<double>("a node coordinate"));
          for (int k = 0; k < (parametric ? dim : 0); ++k) r.next<double>("a parametric coordinate");
        }
        (void)first;
      }
      r.expect_end("Nodes");
    } else if (tok == "$Elements" && v4) {
      const auto nblocks = r.next<std::size_t>("the number of element blocks");
      r.next<std::size_t>("the number of elements");
      r.next<std::size_t>("the smallest element tag");
      r.next<std::size_t>("the largest element tag");
      for (std::size_t b = 0; b < nblocks; ++b) {
        const int dim = r.next<int>("an element block's entity dimension");
        const int tag = r.next<int>("an element block's entity tag");
        RawBlock blk;
        blk.gmsh_type = r.next<int>("an element type");
        const auto n = r.next<std::size_t>("an element block's size");
        const int per = nodes_per_element(element_type_from_gmsh(blk.gmsh_type));
        for (std::size_t i = 0; i < n; ++i) {
          blk.element_tags.push_back(r.next<std::size_t>("an element tag"));
          for (int k = 0; k < per; ++k) blk.node_tags.push_back(r.next<std::size_t>("a node tag"));
        }
        std::vector<Key> keys;
        for (int p : entity_physicals[{dim, tag}]) keys.push_back({dim, p});
        if (!keys.empty()) blocks.emplace_back(std::move(keys), std::move(blk));
      }
      r.expect_end("Elements");
    } else if (tok == "$Nodes") {  // 2.2
      const auto n = r.next<std::size_t>("the number of nodes");
      for (std::size_t i = 0; i < n; ++i) {
        out.node_tags.push_back(r.next<std::size_t>("a node tag"));
        for (int k = 0; k < 3; ++k) out.coords.push_back(r.next<double>("a node coordinate"));
      }
      r.expect_end("Nodes");
    } else if (tok == "$Elements") {  // 2.2
      const auto n = r.next<std::size_t>("the number of elements");
      for (std::size_t i = 0; i < n; ++i) {
        const auto id = r.next<std::size_t>("an element tag");
        const int type = r.next<int>("an element type");
        const int ntags = r.next<int>("the number of element tags");
        int physical = 0;
        for (int k = 0; k < ntags; ++k) {
          const int t = r.next<int>("an element tag value");
          if (k == 0) physical = t;
        }
        const ElementType et = element_type_from_gmsh(type);
        const int per = nodes_per_element(et);
        std::vector<std::size_t> nodes;
        for (int k = 0; k < per; ++k) nodes.push_back(r.next<std::size_t>("a node tag"));
        if (ntags == 0 || physical == 0) continue;  // in no physical group
        const Key key{element_dim(et), physical};
        if (blocks2.empty() || blocks2.back().first != key ||
            blocks2.back().second.gmsh_type != type) {
          blocks2.push_back({key, RawBlock{type, {}, {}}});
        }
        blocks2.back().second.element_tags.push_back(id);
        auto& nt = blocks2.back().second.node_tags;
        nt.insert(nt.end(), nodes.begin(), nodes.end());
      }
      r.expect_end("Elements");
    } else if (tok.size() > 1 && tok[0] == '$' && tok.rfind("$End", 0) != 0) {
      r.expect_end(tok.substr(1));  // a section read_mesh does not use
    }
  }

  // Physical groups in (dimension, tag) order, as gmsh's API lists them.
  std::set<Key> keys;
  for (const auto& [k, blk] : blocks)
    for (const Key& key : k) keys.insert(key);
  for (const auto& [key, blk] : blocks2) keys.insert(key);
  for (const Key& key : keys) {
    RawGroup g;
    g.dim = key.first;
    g.tag = key.second;
    if (auto it = names.find(key); it != names.end()) g.name = it->second;
    for (const auto& [k, blk] : blocks)
      if (std::find(k.begin(), k.end(), key) != k.end()) g.blocks.push_back(blk);
    for (const auto& [k, blk] : blocks2)
      if (k == key) g.blocks.push_back(blk);
    out.groups.push_back(std::move(g));
  }
  return true;
}

}  // namespace partita::mesh
