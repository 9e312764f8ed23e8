#pragma once
// The Partita wire format: message types and their binary encoding. PROTOCOL.md beside this
// folder is the normative description; this header is its C++ mirror. Every message is ONE
// ZeroMQ frame: a 16-byte header followed by a body. All integers and doubles little-endian.
//
//   header: u32 magic 0x41545250 ("PRTA" in byte order) | u16 version | u16 type | u64 body bytes
//   string: u32 byte count | UTF-8 bytes (no terminator)
//   field:  string name | u32 components | u64 value count | f64 values[count]
//           (count = points * components, point-major: x0 y0 x1 y1 ...)
//   mesh:   string name | u32 dim | u64 coordinate count | f64 coords[count] (point-major) |
//           u32 cell vertices (0 none, 2 segments, 3 triangles) | u64 index count | u32 indices
//   list:   u32 element count | elements
//   bytes:  u64 byte count | bytes (an opaque participant state blob)
//   Bodies (in order): Hello    string participant | string token | list<mesh> | u32 capabilities
//                      Welcome  f64 window | f64 end | u64 windows | u32 implicit |
//                               list<spec reads> | list<spec writes> | u32 restarted | bytes state
//                               (spec: string name | string mesh | u32 components)
//                      Initial  list<field>
//                      Advance  f64 dt | f64 compute_seconds | list<field> | u32 has_state |
//                               bytes state
//                      Step     u32 flags | u64 window | u32 iteration | f64 time | list<field>
//                      Finalize, Bye: empty          Error  u32 code | string text
//
// Structural rules decode() enforces (semantic ones, such as which fields a participant may
// write, belong to Participant and Hub): strings are valid UTF-8; components >= 1 and the value
// count a multiple of it; mesh dim 1..3 and the coordinate count a multiple of it; no bytes
// after the last element; restarted and has_state are 0 or 1, and 0 comes with an empty state;
// mesh cells as described above, every index below the mesh's point count.
// Non-finite doubles pass: the coupler judges them, with diagnostics.
//
// decode() never trusts a length: it checks every count against the bytes left and against the
// size limit, and throws ProtocolError naming what was wrong (never crashes, never over-reads).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "partita/common/error.hpp"

namespace partita::wire {

inline constexpr std::uint32_t kMagic = 0x41545250u;  // bytes 'P' 'R' 'T' 'A'
inline constexpr std::uint16_t kVersion = 3;  // 3: meshes carry cells (segments, triangles)
inline constexpr std::size_t kHeaderBytes = 16;
inline constexpr std::size_t kDefaultMaxMessageBytes = std::size_t{1} << 30;  // 1 GiB

enum class Type : std::uint16_t {
  Hello = 1,     // participant -> coupler: name, token, meshes
  Welcome = 2,   // coupler -> participant: window, end time, fields to read and write
  Initial = 3,   // participant -> coupler: initial values of the fields it writes
  Advance = 4,   // participant -> coupler: fields written this iteration, time taken
  Step = 5,      // coupler -> participant: what to do next, fields to read
  Finalize = 6,  // participant -> coupler: done
  Bye = 7,       // coupler -> participant: acknowledged, you may exit
  Error = 8,     // either way: something went wrong; text says what
};

// Step flags (bit set).
inline constexpr std::uint32_t kOngoing = 1u << 0;          // more windows follow
inline constexpr std::uint32_t kWindowComplete = 1u << 1;   // your last window was accepted
inline constexpr std::uint32_t kWriteCheckpoint = 1u << 2;  // save your state now
inline constexpr std::uint32_t kReadCheckpoint = 1u << 3;   // restore the saved state now
inline constexpr std::uint32_t kSaveState = 1u << 4;  // send your state with the next Advance

// Hello capabilities (bit set; other bits are reserved, sent as 0 and ignored).
inline constexpr std::uint32_t kCanSaveState = 1u << 0;  // answers kSaveState (restartable)

enum class ErrorCode : std::uint32_t {
  BadMagic = 1,
  VersionMismatch = 2,
  BadToken = 3,
  UnknownType = 4,
  Truncated = 5,
  Oversized = 6,
  Unexpected = 7,  // a valid message at the wrong time
  FieldMismatch = 8,
  CouplingFailed = 9,  // the coupler is stopping the run
  ParticipantFailed = 10,
  Malformed = 11,  // counts or strings inconsistent
};

struct FieldData {
  std::string name;
  std::uint32_t components = 1;
  std::vector<double> values;  // points * components
  bool operator==(const FieldData&) const = default;
};

struct MeshDecl {
  std::string name;
  std::uint32_t dim = 1;
  std::vector<double> coords;  // points * dim
  // Optional cells for mappings that project onto the partner's elements: 0 (none), 2
  // (segments) or 3 (triangles) indices per cell, into this mesh's points.
  std::uint32_t cell_vertices = 0;
  std::vector<std::uint32_t> cells;
  bool operator==(const MeshDecl&) const = default;
};

struct FieldSpec {
  std::string name;
  std::string mesh;
  std::uint32_t components = 1;
  bool operator==(const FieldSpec&) const = default;
};

struct Hello {
  std::string participant;
  std::string token;
  std::vector<MeshDecl> meshes;
  std::uint32_t capabilities = 0;  // kCanSaveState
  bool operator==(const Hello&) const = default;
};
struct Welcome {
  double window_size = 0;  // s
  double end_time = 0;     // s
  std::uint64_t windows = 0;
  std::uint32_t implicit = 0;  // 1: expect checkpoint requests
  std::vector<FieldSpec> reads;
  std::vector<FieldSpec> writes;
  std::uint32_t restarted = 0;      // 1: this run continues from a checkpoint
  std::vector<std::uint8_t> state;  // the participant's saved state (restarted only)
  bool operator==(const Welcome&) const = default;
};
// Initial and Advance carry every field of the Welcome's writes exactly once; a Step with
// kOngoing carries every read field exactly once (without kOngoing it may carry none). Sizes are
// points(mesh) * components. The Hub and the Participant enforce this (FieldMismatch).
struct Initial {
  std::vector<FieldData> fields;
  bool operator==(const Initial&) const = default;
};
struct Advance {
  double dt = 0;               // s, the step the participant took (must equal the window)
  double compute_seconds = 0;  // wall time spent solving since the last Step
  std::vector<FieldData> fields;
  std::uint32_t has_state = 0;      // 1: answers a Step with kSaveState
  std::vector<std::uint8_t> state;  // state at the start of this window (has_state only)
  bool operator==(const Advance&) const = default;
};
struct Step {
  std::uint32_t flags = 0;
  std::uint64_t window = 0;     // 0-based index of the window to solve next
  std::uint32_t iteration = 0;  // 0-based coupling iteration within that window
  double time = 0;              // s, start time of that window
  std::vector<FieldData> fields;
  bool operator==(const Step&) const = default;
};
struct Finalize {
  bool operator==(const Finalize&) const = default;
};
struct Bye {
  bool operator==(const Bye&) const = default;
};
struct ErrorMsg {
  ErrorCode code = ErrorCode::Malformed;
  std::string text;
  bool operator==(const ErrorMsg&) const = default;
};

using Message = std::variant<Hello, Welcome, Initial, Advance, Step, Finalize, Bye, ErrorMsg>;

class ProtocolError : public CommunicationError {
 public:
  ProtocolError(ErrorCode code, const std::string& what) : CommunicationError(what), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

Type type_of(const Message& m);
const char* type_name(Type t);             // "Hello", ..., or "unknown"
const char* error_code_name(ErrorCode c);  // "BadMagic", ..., or "unknown"

// Encodes into a new byte buffer (header included). Throws ProtocolError(Malformed) for a
// message decode() would reject (0 components, a value count not a multiple of components, mesh
// dim outside 1..3, a string or list longer than its u32 count allows).
std::vector<std::byte> encode(const Message& m);
// Size encode() would produce, to encode in place into a pre-sized buffer.
std::size_t encoded_size(const Message& m);
void encode_into(const Message& m, std::span<std::byte> out);  // out.size() == encoded_size(m)
// Decodes one frame; throws ProtocolError on anything malformed, with a message naming the
// message type, the element (e.g. "field #2 `pressure`"), the byte offset and the problem.
// A frame longer than max_message_bytes is Oversized before anything else is looked at.
Message decode(std::span<const std::byte> frame,
               std::size_t max_message_bytes = kDefaultMaxMessageBytes);

}  // namespace partita::wire
