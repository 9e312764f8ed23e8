// The wire codec. One layout description per message (the `layout` overloads) drives both the
// size pass and the write pass, so encoded_size() and encode_into() cannot disagree. decode() is
// hand-written because every read must be checked against what is left of the frame.
#include "partita/interfaces/wire.hpp"

#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace partita::wire {

namespace {

constexpr bool kHostLittleEndian = std::endian::native == std::endian::little;

// Integers are assembled byte by byte so the result does not depend on host endianness and never
// dereferences an unaligned pointer; compilers turn these loops into single moves.
template <class T>
void store_le(std::byte* p, T v) {
  static_assert(std::is_unsigned_v<T>);
  for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xffu);
}

template <class T>
T load_le(const std::byte* p) {
  static_assert(std::is_unsigned_v<T>);
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    v |= static_cast<T>(std::to_integer<T>(p[i]) << (8 * i));
  return v;
}

// --- encoding -------------------------------------------------------------------------------

[[noreturn]] void encode_fail(const std::string& what) {
  throw ProtocolError(ErrorCode::Malformed, "cannot encode: " + what);
}

// What is wrong with a mesh's cells (empty when nothing): cell_vertices 0 (no cells, then no
// indices), 2 (segments) or 3 (triangles); the index count a multiple of it; every index a point.
std::string cells_problem(std::uint32_t cell_vertices, const std::vector<std::uint32_t>& cells,
                          std::size_t points) {
  if (cell_vertices == 0) {
    if (!cells.empty())
      return "cell vertices is 0 (no cells) but " + std::to_string(cells.size()) +
             " cell indices follow";
    return {};
  }
  if (cell_vertices != 2 && cell_vertices != 3)
    return "cell vertices is " + std::to_string(cell_vertices) +
           " (accepted: 0 = no cells, 2 = segments, 3 = triangles)";
  if (cells.size() % cell_vertices != 0)
    return "cell index count " + std::to_string(cells.size()) + " is not a multiple of " +
           std::to_string(cell_vertices) + " cell vertices";
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (cells[i] >= points)
      return "cell index #" + std::to_string(i) + " is " + std::to_string(cells[i]) +
             ", but the mesh has " + std::to_string(points) + " points";
  return {};
}

// Counts bytes; validates what decode() would reject so a bad message fails at the sender.
class Sizer {
 public:
  void u16(std::uint16_t) { n_ += 2; }
  void u32(std::uint32_t) { n_ += 4; }
  void u64(std::uint64_t) { n_ += 8; }
  void f64(double) { n_ += 8; }
  void str(const std::string& s) {
    if (s.size() > std::numeric_limits<std::uint32_t>::max())
      encode_fail("string of " + std::to_string(s.size()) + " bytes exceeds the u32 length field");
    n_ += 4 + s.size();
  }
  void f64s(const std::vector<double>& v) { n_ += 8 * v.size(); }
  void u32s(const std::vector<std::uint32_t>& v) { n_ += 4 * v.size(); }
  void blob(const std::vector<std::uint8_t>& b) { n_ += 8 + b.size(); }
  template <class C>
  void count(const C& c) {
    if (c.size() > std::numeric_limits<std::uint32_t>::max())
      encode_fail("list of " + std::to_string(c.size()) + " elements exceeds the u32 count field");
    n_ += 4;
  }
  static constexpr bool kChecks = true;
  std::size_t bytes() const { return n_; }

 private:
  std::size_t n_ = 0;
};

class Writer {
 public:
  explicit Writer(std::byte* p) : p_(p) {}
  void u16(std::uint16_t v) { store_le(take(2), v); }
  void u32(std::uint32_t v) { store_le(take(4), v); }
  void u64(std::uint64_t v) { store_le(take(8), v); }
  void f64(double v) { store_le(take(8), std::bit_cast<std::uint64_t>(v)); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    if (!s.empty()) std::memcpy(take(s.size()), s.data(), s.size());
  }
  void f64s(const std::vector<double>& v) {
    if (v.empty()) return;
    std::byte* dst = take(8 * v.size());
    if constexpr (kHostLittleEndian) {
      std::memcpy(dst, v.data(), 8 * v.size());
    } else {
      for (std::size_t i = 0; i < v.size(); ++i)
        store_le(dst + 8 * i, std::bit_cast<std::uint64_t>(v[i]));
    }
  }
  void u32s(const std::vector<std::uint32_t>& v) {
    for (const std::uint32_t x : v) u32(x);
  }
  void blob(const std::vector<std::uint8_t>& b) {
    u64(b.size());
    if (!b.empty()) std::memcpy(take(b.size()), b.data(), b.size());
  }
  template <class C>
  void count(const C& c) {
    u32(static_cast<std::uint32_t>(c.size()));
  }
  static constexpr bool kChecks = false;

 private:
  std::byte* take(std::size_t n) {
    std::byte* at = p_;
    p_ += n;
    return at;
  }
  std::byte* p_;
};

template <class S>
void layout(S& s, const FieldData& f) {
  if constexpr (S::kChecks) {
    if (f.components == 0) encode_fail("field `" + f.name + "` has 0 components");
    if (f.values.size() % f.components != 0)
      encode_fail("field `" + f.name + "` has " + std::to_string(f.values.size()) +
                  " values, not a multiple of its " + std::to_string(f.components) + " components");
  }
  s.str(f.name);
  s.u32(f.components);
  s.u64(f.values.size());
  s.f64s(f.values);
}

template <class S>
void layout(S& s, const MeshDecl& m) {
  if constexpr (S::kChecks) {
    if (m.dim < 1 || m.dim > 3)
      encode_fail("mesh `" + m.name + "` has dim " + std::to_string(m.dim) +
                  " (accepted: 1, 2, 3)");
    if (m.coords.size() % m.dim != 0)
      encode_fail("mesh `" + m.name + "` has " + std::to_string(m.coords.size()) +
                  " coordinates, not a multiple of its dim " + std::to_string(m.dim));
    if (const std::string why = cells_problem(m.cell_vertices, m.cells, m.coords.size() / m.dim);
        !why.empty())
      encode_fail("mesh `" + m.name + "`: " + why);
  }
  s.str(m.name);
  s.u32(m.dim);
  s.u64(m.coords.size());
  s.f64s(m.coords);
  s.u32(m.cell_vertices);
  s.u64(m.cells.size());
  s.u32s(m.cells);
}

template <class S>
void layout(S& s, const FieldSpec& f) {
  s.str(f.name);
  s.str(f.mesh);
  s.u32(f.components);
}

template <class S, class T>
void layout_list(S& s, const std::vector<T>& items) {
  s.count(items);
  for (const auto& i : items) layout(s, i);
}

template <class S>
void layout(S& s, const Hello& m) {
  s.str(m.participant);
  s.str(m.token);
  layout_list(s, m.meshes);
  s.u32(m.capabilities);
}
// A state blob travels with a flag; decode() requires flag 0 to come with an empty blob.
template <class S>
void layout_state(S& s, std::uint32_t flag, const std::vector<std::uint8_t>& state,
                  const char* what) {
  if constexpr (S::kChecks) {
    if (flag > 1) encode_fail(std::string(what) + " is " + std::to_string(flag) + " (0 or 1)");
    if (flag == 0 && !state.empty())
      encode_fail(std::string(what) + " is 0 but a state of " + std::to_string(state.size()) +
                  " bytes is attached");
  }
  s.u32(flag);
  s.blob(state);
}
template <class S>
void layout(S& s, const Welcome& m) {
  s.f64(m.window_size);
  s.f64(m.end_time);
  s.u64(m.windows);
  s.u32(m.implicit);
  layout_list(s, m.reads);
  layout_list(s, m.writes);
  layout_state(s, m.restarted, m.state, "Welcome restarted flag");
}
template <class S>
void layout(S& s, const Initial& m) {
  layout_list(s, m.fields);
}
template <class S>
void layout(S& s, const Advance& m) {
  s.f64(m.dt);
  s.f64(m.compute_seconds);
  layout_list(s, m.fields);
  layout_state(s, m.has_state, m.state, "Advance has_state flag");
}
template <class S>
void layout(S& s, const Step& m) {
  s.u32(m.flags);
  s.u64(m.window);
  s.u32(m.iteration);
  s.f64(m.time);
  layout_list(s, m.fields);
}
template <class S>
void layout(S&, const Finalize&) {}
template <class S>
void layout(S&, const Bye&) {}
template <class S>
void layout(S& s, const ErrorMsg& m) {
  s.u32(static_cast<std::uint32_t>(m.code));
  s.str(m.text);
}

// --- decoding -------------------------------------------------------------------------------

// RFC 3629 UTF-8: no overlong forms, no surrogates, nothing above U+10FFFF.
bool valid_utf8(const unsigned char* s, std::size_t n) {
  std::size_t i = 0;
  while (i < n) {
    const unsigned c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len;
    unsigned lo = 0x80, hi = 0xbf;  // allowed range of the second byte
    if (c >= 0xc2 && c <= 0xdf) {
      len = 2;
    } else if (c >= 0xe0 && c <= 0xef) {
      len = 3;
      if (c == 0xe0) lo = 0xa0;
      if (c == 0xed) hi = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      len = 4;
      if (c == 0xf0) lo = 0x90;
      if (c == 0xf4) hi = 0x8f;
    } else {
      return false;
    }
    if (n - i < len) return false;
    if (s[i + 1] < lo || s[i + 1] > hi) return false;
    for (std::size_t k = 2; k < len; ++k)
      if (s[i + k] < 0x80 || s[i + k] > 0xbf) return false;
    i += len;
  }
  return true;
}

// Reads a body. `where_` names the element being read ("field #2 `p`") for error messages; byte
// offsets in messages count from the start of the frame, header included.
class Reader {
 public:
  Reader(std::span<const std::byte> frame, std::size_t max_bytes, Type type)
      : frame_(frame), pos_(kHeaderBytes), max_(max_bytes), type_(type) {}

  std::uint16_t u16(const char* what) { return load_le<std::uint16_t>(take(2, what)); }
  std::uint32_t u32(const char* what) { return load_le<std::uint32_t>(take(4, what)); }
  std::uint64_t u64(const char* what) { return load_le<std::uint64_t>(take(8, what)); }
  double f64(const char* what) { return std::bit_cast<double>(u64(what)); }

  std::string str(const char* what) {
    const std::size_t at = pos_;
    const std::uint64_t n = u32(what);
    check_claim(n, 1, what, "bytes");
    const auto* p = reinterpret_cast<const unsigned char*>(take(static_cast<std::size_t>(n), what));
    if (!valid_utf8(p, static_cast<std::size_t>(n)))
      fail(ErrorCode::Malformed,
           std::string(what) + " (string at byte " + std::to_string(at) + ") is not valid UTF-8");
    return std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n));
  }

  std::vector<double> f64s(std::uint64_t count, const char* what) {
    check_claim(count, 8, what, "doubles");
    const std::size_t n = static_cast<std::size_t>(count);
    std::vector<double> v(n);
    const std::byte* src = take(8 * n, what);
    if constexpr (kHostLittleEndian) {
      if (n != 0) std::memcpy(v.data(), src, 8 * n);
    } else {
      for (std::size_t i = 0; i < n; ++i)
        v[i] = std::bit_cast<double>(load_le<std::uint64_t>(src + 8 * i));
    }
    return v;
  }

  std::vector<std::uint32_t> u32s(std::uint64_t count, const char* what) {
    check_claim(count, 4, what, "indices");
    const std::size_t n = static_cast<std::size_t>(count);
    std::vector<std::uint32_t> v(n);
    const std::byte* src = take(4 * n, what);
    for (std::size_t i = 0; i < n; ++i) v[i] = load_le<std::uint32_t>(src + 4 * i);
    return v;
  }

  // A u64-counted byte blob.
  std::vector<std::uint8_t> blob(const char* what) {
    const std::uint64_t n = u64(what);
    check_claim(n, 1, what, "bytes");
    const std::byte* p = take(static_cast<std::size_t>(n), what);
    std::vector<std::uint8_t> out(static_cast<std::size_t>(n));
    if (n) std::memcpy(out.data(), p, static_cast<std::size_t>(n));
    return out;
  }

  // A u32 element count; each element takes at least min_bytes, which bounds the count by the
  // bytes left before anything is allocated.
  std::uint32_t count(std::size_t min_bytes, const char* what) {
    const std::uint32_t n = u32(what);
    check_claim(n, min_bytes, what, "elements");
    return n;
  }

  void finish() {
    if (pos_ != frame_.size())
      fail(ErrorCode::Malformed, std::to_string(frame_.size() - pos_) +
                                     " trailing bytes after the last element (body ends at byte " +
                                     std::to_string(pos_) + " of " + std::to_string(frame_.size()) +
                                     ")");
  }

  void set_where(std::string w) { where_ = std::move(w); }

  [[noreturn]] void fail(ErrorCode code, const std::string& problem) const {
    std::string msg = std::string(type_name(type_)) + " message";
    if (!where_.empty()) msg += ", " + where_;
    throw ProtocolError(code, msg + ": " + problem);
  }

 private:
  // Checks a claimed element count against the size limit (Oversized) and the bytes left
  // (Truncated). Divisions, not multiplications, so a hostile count cannot overflow.
  void check_claim(std::uint64_t n, std::size_t unit, const char* what, const char* unit_name) {
    const std::size_t left = frame_.size() - pos_;
    const std::uint64_t limit_units = (max_ - kHeaderBytes) / unit;
    if (n > limit_units)
      fail(ErrorCode::Oversized, std::string(what) + " claims " + std::to_string(n) + " " +
                                     unit_name + ", more than the message size limit of " +
                                     std::to_string(max_) + " bytes allows");
    if (n > left / unit)
      fail(ErrorCode::Truncated, std::string(what) + " claims " + std::to_string(n) + " " +
                                     unit_name + " (at least " + std::to_string(n * unit) +
                                     " bytes) but only " + std::to_string(left) +
                                     " bytes are left at byte " + std::to_string(pos_));
  }

  const std::byte* take(std::size_t n, const char* what) {
    const std::size_t left = frame_.size() - pos_;
    if (n > left)
      fail(ErrorCode::Truncated, std::string(what) + " needs " + std::to_string(n) +
                                     " bytes at byte " + std::to_string(pos_) + " but only " +
                                     std::to_string(left) + " are left");
    const std::byte* at = frame_.data() + pos_;
    pos_ += n;
    return at;
  }

  std::span<const std::byte> frame_;
  std::size_t pos_;
  std::size_t max_;
  Type type_;
  std::string where_;
};

// Smallest encodings, used to bound element counts before allocating.
constexpr std::size_t kMinFieldBytes = 4 + 4 + 8;  // empty name, components, count
constexpr std::size_t kMinMeshBytes = 4 + 4 + 8 + 4 + 8;  // empty name, dim, counts, cells
constexpr std::size_t kMinSpecBytes = 4 + 4 + 4;   // two empty strings, components

std::string backticked(const std::string& s) { return "`" + s + "`"; }

FieldData read_field(Reader& r, std::size_t index, const char* list) {
  const std::string where = std::string(list) + " #" + std::to_string(index);
  r.set_where(where);
  FieldData f;
  f.name = r.str("field name");
  r.set_where(where + " " + backticked(f.name));
  f.components = r.u32("components");
  const std::uint64_t n = r.u64("value count");
  if (f.components == 0) r.fail(ErrorCode::Malformed, "components is 0 (must be at least 1)");
  if (n % f.components != 0)
    r.fail(ErrorCode::Malformed, "value count " + std::to_string(n) + " is not a multiple of " +
                                     std::to_string(f.components) + " components");
  f.values = r.f64s(n, "value count");
  return f;
}

std::vector<FieldData> read_fields(Reader& r) {
  r.set_where("");
  const std::uint32_t n = r.count(kMinFieldBytes, "field count");
  std::vector<FieldData> out;
  out.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) out.push_back(read_field(r, i + 1, "field"));
  return out;
}

MeshDecl read_mesh(Reader& r, std::size_t index) {
  const std::string where = "mesh #" + std::to_string(index);
  r.set_where(where);
  MeshDecl m;
  m.name = r.str("mesh name");
  r.set_where(where + " " + backticked(m.name));
  m.dim = r.u32("dim");
  const std::uint64_t n = r.u64("coordinate count");
  if (m.dim < 1 || m.dim > 3)
    r.fail(ErrorCode::Malformed, "dim is " + std::to_string(m.dim) + " (accepted: 1, 2, 3)");
  if (n % m.dim != 0)
    r.fail(ErrorCode::Malformed, "coordinate count " + std::to_string(n) +
                                     " is not a multiple of dim " + std::to_string(m.dim));
  m.coords = r.f64s(n, "coordinate count");
  m.cell_vertices = r.u32("cell vertices");
  const std::uint64_t k = r.u64("cell index count");
  m.cells = r.u32s(k, "cell index count");
  if (const std::string why = cells_problem(m.cell_vertices, m.cells, m.coords.size() / m.dim);
      !why.empty())
    r.fail(ErrorCode::Malformed, why);
  return m;
}

std::vector<FieldSpec> read_specs(Reader& r, const char* list) {
  r.set_where(std::string(list) + " list");
  const std::uint32_t n = r.count(kMinSpecBytes, "spec count");
  std::vector<FieldSpec> out;
  out.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::string where = std::string(list) + " #" + std::to_string(i + 1);
    r.set_where(where);
    FieldSpec s;
    s.name = r.str("field name");
    r.set_where(where + " " + backticked(s.name));
    s.mesh = r.str("mesh name");
    s.components = r.u32("components");
    if (s.components == 0) r.fail(ErrorCode::Malformed, "components is 0 (must be at least 1)");
    out.push_back(std::move(s));
  }
  return out;
}

void read_state(Reader& r, std::uint32_t& flag, std::vector<std::uint8_t>& state,
                const char* what) {
  flag = r.u32(what);
  if (flag > 1)
    r.fail(ErrorCode::Malformed, std::string(what) + " is " + std::to_string(flag) +
                                     " (accepted: 0, 1)");
  state = r.blob("state byte count");
  if (flag == 0 && !state.empty())
    r.fail(ErrorCode::Malformed, std::string(what) + " is 0 but a state of " +
                                     std::to_string(state.size()) + " bytes follows");
}

Message read_body(Reader& r, Type t) {
  switch (t) {
    case Type::Hello: {
      Hello m;
      m.participant = r.str("participant name");
      m.token = r.str("token");
      const std::uint32_t n = r.count(kMinMeshBytes, "mesh count");
      m.meshes.reserve(n);
      for (std::uint32_t i = 0; i < n; ++i) m.meshes.push_back(read_mesh(r, i + 1));
      r.set_where("");
      m.capabilities = r.u32("capabilities");
      return m;
    }
    case Type::Welcome: {
      Welcome m;
      m.window_size = r.f64("window size");
      m.end_time = r.f64("end time");
      m.windows = r.u64("window count");
      m.implicit = r.u32("implicit flag");
      m.reads = read_specs(r, "read");
      m.writes = read_specs(r, "write");
      r.set_where("");
      read_state(r, m.restarted, m.state, "restarted flag");
      return m;
    }
    case Type::Initial:
      return Initial{read_fields(r)};
    case Type::Advance: {
      Advance m;
      m.dt = r.f64("dt");
      m.compute_seconds = r.f64("compute seconds");
      m.fields = read_fields(r);
      r.set_where("");
      read_state(r, m.has_state, m.state, "has_state flag");
      return m;
    }
    case Type::Step: {
      Step m;
      m.flags = r.u32("flags");
      m.window = r.u64("window");
      m.iteration = r.u32("iteration");
      m.time = r.f64("time");
      m.fields = read_fields(r);
      return m;
    }
    case Type::Finalize:
      return Finalize{};
    case Type::Bye:
      return Bye{};
    case Type::Error: {
      ErrorMsg m;
      // Codes this version does not know are kept as they are (a newer peer may send them).
      m.code = static_cast<ErrorCode>(r.u32("error code"));
      m.text = r.str("error text");
      return m;
    }
  }
  r.fail(ErrorCode::UnknownType, "unknown type");
}

std::string hex32(std::uint32_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s = "0x";
  for (int i = 7; i >= 0; --i) s += digits[(v >> (4 * i)) & 0xfu];
  return s;
}

}  // namespace

Type type_of(const Message& m) {
  return static_cast<Type>(m.index() + 1);  // the variant lists the types in wire order
}

const char* type_name(Type t) {
  switch (t) {
    case Type::Hello:
      return "Hello";
    case Type::Welcome:
      return "Welcome";
    case Type::Initial:
      return "Initial";
    case Type::Advance:
      return "Advance";
    case Type::Step:
      return "Step";
    case Type::Finalize:
      return "Finalize";
    case Type::Bye:
      return "Bye";
    case Type::Error:
      return "Error";
  }
  return "unknown";
}

const char* error_code_name(ErrorCode c) {
  switch (c) {
    case ErrorCode::BadMagic:
      return "BadMagic";
    case ErrorCode::VersionMismatch:
      return "VersionMismatch";
    case ErrorCode::BadToken:
      return "BadToken";
    case ErrorCode::UnknownType:
      return "UnknownType";
    case ErrorCode::Truncated:
      return "Truncated";
    case ErrorCode::Oversized:
      return "Oversized";
    case ErrorCode::Unexpected:
      return "Unexpected";
    case ErrorCode::FieldMismatch:
      return "FieldMismatch";
    case ErrorCode::CouplingFailed:
      return "CouplingFailed";
    case ErrorCode::ParticipantFailed:
      return "ParticipantFailed";
    case ErrorCode::Malformed:
      return "Malformed";
  }
  return "unknown";
}

std::size_t encoded_size(const Message& m) {
  Sizer s;
  std::visit([&](const auto& body) { layout(s, body); }, m);
  return kHeaderBytes + s.bytes();
}

void encode_into(const Message& m, std::span<std::byte> out) {
  const std::size_t total = encoded_size(m);
  if (out.size() != total)
    throw std::invalid_argument("wire::encode_into: buffer of " + std::to_string(out.size()) +
                                " bytes, message needs " + std::to_string(total));
  Writer w(out.data());
  w.u32(kMagic);
  w.u16(kVersion);
  w.u16(static_cast<std::uint16_t>(type_of(m)));
  w.u64(total - kHeaderBytes);
  std::visit([&](const auto& body) { layout(w, body); }, m);
}

std::vector<std::byte> encode(const Message& m) {
  std::vector<std::byte> out(encoded_size(m));
  encode_into(m, out);
  return out;
}

Message decode(std::span<const std::byte> frame, std::size_t max_message_bytes) {
  const std::size_t max = std::max(max_message_bytes, kHeaderBytes);
  auto fail = [](ErrorCode c, const std::string& what) -> void { throw ProtocolError(c, what); };
  if (frame.size() > max)
    fail(ErrorCode::Oversized, "frame of " + std::to_string(frame.size()) +
                                   " bytes exceeds the message size limit of " +
                                   std::to_string(max) + " bytes");
  // Magic first (on whatever bytes there are), so a stranger's short frame is named as such.
  const std::size_t magic_bytes = std::min<std::size_t>(frame.size(), 4);
  std::byte expected[4];
  store_le(expected, kMagic);
  if (magic_bytes > 0 && std::memcmp(frame.data(), expected, magic_bytes) != 0) {
    std::uint32_t got = 0;
    for (std::size_t i = 0; i < magic_bytes; ++i)
      got |= std::to_integer<std::uint32_t>(frame[i]) << (8 * i);
    fail(ErrorCode::BadMagic, "bad magic " + hex32(got) + " (expected " + hex32(kMagic) +
                                  ", the bytes \"PRTA\"): not a Partita message");
  }
  if (frame.size() < kHeaderBytes)
    fail(ErrorCode::Truncated, "frame of " + std::to_string(frame.size()) +
                                   " bytes is shorter than the " + std::to_string(kHeaderBytes) +
                                   "-byte header");
  const auto version = load_le<std::uint16_t>(frame.data() + 4);
  if (version != kVersion)
    fail(ErrorCode::VersionMismatch, "peer speaks Partita wire version " + std::to_string(version) +
                                         ", this side speaks version " + std::to_string(kVersion));
  const auto raw_type = load_le<std::uint16_t>(frame.data() + 6);
  if (raw_type < static_cast<std::uint16_t>(Type::Hello) ||
      raw_type > static_cast<std::uint16_t>(Type::Error))
    fail(ErrorCode::UnknownType, "unknown message type " + std::to_string(raw_type) +
                                     " (known: 1 Hello, 2 Welcome, 3 Initial, 4 Advance, 5 Step, "
                                     "6 Finalize, 7 Bye, 8 Error)");
  const Type type = static_cast<Type>(raw_type);
  const auto body = load_le<std::uint64_t>(frame.data() + 8);
  const std::size_t have = frame.size() - kHeaderBytes;
  const std::string prefix = std::string(type_name(type)) + " message: ";
  if (body > max - kHeaderBytes)
    fail(ErrorCode::Oversized, prefix + "header claims a body of " + std::to_string(body) +
                                   " bytes, more than the message size limit of " +
                                   std::to_string(max) + " bytes allows");
  if (body > have)
    fail(ErrorCode::Truncated, prefix + "header claims a body of " + std::to_string(body) +
                                   " bytes but the frame holds only " + std::to_string(have));
  if (body < have)
    fail(ErrorCode::Malformed, prefix + "frame holds " + std::to_string(have) +
                                   " bytes after the header but the header claims " +
                                   std::to_string(body) + " (" + std::to_string(have - body) +
                                   " trailing bytes)");
  Reader r(frame, max, type);
  Message m = read_body(r, type);
  r.set_where("");
  r.finish();
  return m;
}

}  // namespace partita::wire
