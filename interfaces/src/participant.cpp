// The participant library over a ZeroMQ DEALER socket. One request (Hello, Initial, Advance,
// Finalize) is outstanding at a time and every call blocks for the coupler's reply, so the
// coupler decides when each participant runs. Everything the coupler needs to know about a failure
// here is sent to it as an Error message before the local exception leaves, so the run stops at
// once with this participant's reason instead of waiting for a timeout.
#include "partita/interfaces/participant.hpp"

#include "partita/common/exit_status.hpp"
#include "partita/interfaces/framing.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <zmq.hpp>

#include "partita/common/strings.hpp"

namespace partita {

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kLingerMs = 1000;  // time a final Error/Finalize may take to leave at close

std::vector<std::string> names_of(const std::vector<wire::FieldSpec>& specs) {
  std::vector<std::string> out;
  for (const auto& s : specs) out.push_back(s.name);
  return out;
}

std::string accepted(const std::vector<std::string>& names) {
  return names.empty() ? "none" : join_quoted(names);
}

const wire::FieldSpec* find_spec(const std::vector<wire::FieldSpec>& specs,
                                 const std::string& name) {
  for (const auto& s : specs)
    if (s.name == name) return &s;
  return nullptr;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& names) {
  const std::string near = nearest_name(word, names);
  return near.empty() ? "" : " (did you mean " + backticked(near) + "?)";
}

}  // namespace

struct Participant::Impl {
  enum class State { Created, Joining, Running, Finished, Failed };
  struct Mesh {
    int dim = 1;
    std::vector<double> coords;
    std::uint32_t cell_vertices = 0;
    std::vector<std::uint32_t> cells;
    std::size_t points() const { return coords.size() / static_cast<std::size_t>(dim); }
  };

  Options opt;
  zmq::context_t ctx{1};
  zmq::socket_t sock{ctx, zmq::socket_type::dealer};
  State state = State::Created;
  std::string failure;  // first failure, repeated by later calls

  std::vector<std::string> mesh_order;  // declaration order, kept in the Hello
  std::map<std::string, Mesh> meshes;
  wire::Welcome welcome;
  std::map<std::string, std::vector<double>> written;   // latest values of written fields
  std::map<std::string, std::vector<double>> received;  // read fields of the last Step
  wire::Step step;                                      // last Step (fields moved to received)
  bool restartable = false;                             // declare_restartable() was called
  std::optional<std::vector<std::uint8_t>> saved;       // save_state() for the next Advance
  Clock::time_point step_arrived{};

  std::string who() const { return "participant " + backticked(opt.name); }

  // --- failure handling ---

  // Sends an Error to the coupler; never throws (used on the way out of failing calls).
  void send_error_quietly(wire::ErrorCode code, const std::string& text) noexcept {
    try {
      send(wire::ErrorMsg{code, text});
    } catch (...) {
      // The coupler is gone or the socket is broken: the local exception carries the reason.
    }
  }

  // A local user error in the middle of the protocol: tell the coupler, remember, throw.
  [[noreturn]] void fail_user(wire::ErrorCode code, const std::string& text) {
    send_error_quietly(code, text);
    state = State::Failed;
    failure = text;
    throw Error(text);
  }
  [[noreturn]] void fail_comm(const std::string& text, bool tell_coupler,
                              wire::ErrorCode code = wire::ErrorCode::Unexpected) {
    if (tell_coupler) send_error_quietly(code, text);
    state = State::Failed;
    failure = text;
    throw CommunicationError(text);
  }

  void require_usable(const char* call) const {
    if (state == State::Failed)
      throw CommunicationError(who() + ": " + call + "() after an earlier failure: " + failure);
    if (state == State::Finished)
      throw Error(who() + ": " + call + "() after finalize(); the run is over");
  }
  void require_running(const char* call) const {
    require_usable(call);
    if (state != State::Running)
      throw Error(who() + ": " + call + "() before initialize(); call initialize() first");
  }

  // --- transport ---

  void send(const wire::Message& m) {
    const std::size_t n = wire::encoded_size(m);
    zmq::message_t msg(n);
    wire::encode_into(m, std::span<std::byte>(static_cast<std::byte*>(msg.data()), n));
    try {
      // DEALER queues while the connection is being set up; sndtimeo bounds a stuck queue. A
      // message longer than a frame goes in frames of kFrameBytes (framing.hpp).
      bool sent = true;
      if (n <= wire::kFrameBytes) {
        sent = static_cast<bool>(sock.send(msg, zmq::send_flags::none));
      } else {
        const auto* bytes = static_cast<const std::byte*>(msg.data());
        for (std::size_t at = 0; sent && at < n; at += wire::kFrameBytes) {
          zmq::message_t part(bytes + at, std::min(wire::kFrameBytes, n - at));
          sent = static_cast<bool>(sock.send(part, zmq::send_flags::none));
        }
      }
      if (!sent)
        throw CommunicationError(who() + ": could not send " + wire::type_name(wire::type_of(m)) +
                                 " to the coupler at " + opt.endpoint + " within " +
                                 format_seconds(opt.timeout_seconds) + " s");
    } catch (const zmq::error_t& e) {
      throw CommunicationError(who() + ": sending " + wire::type_name(wire::type_of(m)) +
                               " to the coupler at " + opt.endpoint + " failed: " + e.what());
    }
  }

  // Waits for the coupler's reply to `request` and decodes it. An Error from the coupler, a
  // timeout or an undecodable frame throw CommunicationError.
  wire::Message receive(const char* request, const char* awaited) {
    const auto start = Clock::now();
    const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(opt.timeout_seconds));
    zmq_pollitem_t item{sock.handle(), 0, ZMQ_POLLIN, 0};
    for (;;) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0)
        fail_comm(who() + ": no reply from the coupler at " + opt.endpoint + " within " +
                      format_seconds(opt.timeout_seconds) + " s while waiting for " + awaited +
                      " (the reply to " + request +
                      "); is the coupler running? (PARTITA_TIMEOUT sets this limit)",
                  true);
      int rc = 0;
      try {
        rc = zmq::poll(&item, 1, left);
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) continue;
        fail_comm(who() + ": polling the coupler socket failed: " + e.what(), false);
      }
      if (rc > 0) break;
    }
    std::vector<zmq::message_t> frames;
    try {
      do {
        frames.emplace_back();
        if (!sock.recv(frames.back(), zmq::recv_flags::dontwait)) frames.pop_back();
      } while (!frames.empty() && frames.back().more());
    } catch (const zmq::error_t& e) {
      fail_comm(who() + ": receiving from the coupler failed: " + e.what(), false);
    }
    if (frames.size() != 1)
      fail_comm(who() + ": the coupler sent a message of " + std::to_string(frames.size()) +
                    " frames while waiting for " + awaited + " (the protocol uses one frame)",
                true, wire::ErrorCode::Malformed);
    wire::Message m;
    try {
      m = wire::decode(std::span<const std::byte>(static_cast<const std::byte*>(frames[0].data()),
                                                  frames[0].size()),
                       opt.max_message_bytes);
    } catch (const wire::ProtocolError& e) {
      fail_comm(who() + ": undecodable reply from the coupler while waiting for " + awaited + ": " +
                    e.what(),
                true, e.code());
    }
    if (const auto* err = std::get_if<wire::ErrorMsg>(&m))
      fail_comm(who() + ": the coupler stopped the run (" + wire::error_code_name(err->code) +
                    "): " + err->text,
                false);
    return m;
  }

  template <class T>
  T expect(wire::Message m, const char* request, const char* awaited) {
    if (auto* t = std::get_if<T>(&m)) return std::move(*t);
    fail_comm(who() + ": the coupler answered " + request + " with " +
                  wire::type_name(wire::type_of(m)) + ", expected " + awaited,
              true);
  }

  // --- content checks ---

  std::size_t expected_size(const wire::FieldSpec& spec) const {
    const auto it = meshes.find(spec.mesh);
    return it == meshes.end() ? 0 : it->second.points() * spec.components;
  }

  // The coupler's Welcome must refer only to meshes this participant declared.
  void check_welcome() {
    std::vector<std::string> problems;
    if (!(welcome.window_size > 0) || !std::isfinite(welcome.window_size))
      problems.push_back("window size " + format_seconds(welcome.window_size) +
                         " s is not a positive number");
    for (const auto* list : {&welcome.reads, &welcome.writes})
      for (const auto& s : *list)
        if (!meshes.count(s.mesh))
          problems.push_back(
              "field " + backticked(s.name) + " lives on mesh " + backticked(s.mesh) +
              ", which this participant did not declare (declared: " + accepted(mesh_order) + ")" +
              did_you_mean(s.mesh, mesh_order));
    if (welcome.restarted && !restartable)
      problems.push_back(
          "it restarts this participant from a checkpoint, but the participant did not call "
          "declare_restartable()");
    if (!problems.empty()) {
      std::string text = who() + ": the coupler's Welcome does not fit this participant: ";
      for (std::size_t i = 0; i < problems.size(); ++i) text += (i ? "; " : "") + problems[i];
      fail_user(wire::ErrorCode::FieldMismatch, text);
    }
  }

  // What is wrong with writing `values` into `field`, or "" when it fits.
  std::string write_problem(const std::string& field, std::size_t size) const {
    const auto names = names_of(welcome.writes);
    const wire::FieldSpec* spec = find_spec(welcome.writes, field);
    if (!spec)
      return who() + ": write() of field " + backticked(field) +
             ", which this participant does not write; it writes " + accepted(names) +
             did_you_mean(field, names);
    const std::size_t want = expected_size(*spec);
    if (size != want)
      return who() + ": write() of field " + backticked(field) + " with " + std::to_string(size) +
             " values; expected " + std::to_string(want) + " (" +
             std::to_string(meshes.at(spec->mesh).points()) + " points of mesh " +
             backticked(spec->mesh) + " x " + std::to_string(spec->components) + " components)";
    return "";
  }

  // Sends Initial or Advance carrying every written field. The values are moved into the
  // message for encoding and moved back afterwards, so a large field is copied once (into the
  // ZeroMQ frame), not twice; they stay available for the next send if the solver does not
  // write again.
  template <class M>
  void send_with_fields(M m) {
    m.fields.reserve(welcome.writes.size());
    for (const auto& s : welcome.writes)
      m.fields.push_back({s.name, s.components, std::move(written.at(s.name))});
    auto restore = [&] {
      for (auto& f : m.fields) written[f.name] = std::move(f.values);
    };
    try {
      send(m);
    } catch (...) {
      restore();
      throw;
    }
    restore();
  }

  // Checks a Step against the read fields and flags, then makes it current.
  void apply_step(wire::Step s) {
    constexpr std::uint32_t known = wire::kOngoing | wire::kWindowComplete |
                                    wire::kWriteCheckpoint | wire::kReadCheckpoint |
                                    wire::kSaveState;
    std::string problem;
    if (s.flags & ~known) {
      problem = "reserved Step flag bits set (flags " + std::to_string(s.flags) + ")";
    } else if ((s.flags & wire::kSaveState) && !restartable) {
      problem = "SaveState flag to a participant that did not declare itself restartable";
    } else if ((s.flags & wire::kSaveState) && !(s.flags & wire::kOngoing)) {
      problem = "SaveState flag on a Step without Ongoing (no Advance follows to carry it)";
    } else if ((s.flags & wire::kSaveState) &&
               (s.iteration != 0 || (s.flags & wire::kReadCheckpoint))) {
      problem = "SaveState flag on iteration " + std::to_string(s.iteration) + " of window " +
                std::to_string(s.window) +
                "; it belongs on a window's first Step (iteration 0, no ReadCheckpoint), where "
                "the participant holds the state at the start of the window";
    } else if ((s.flags & (wire::kWriteCheckpoint | wire::kReadCheckpoint)) && !welcome.implicit) {
      problem = "checkpoint flags in an explicit coupling (the Welcome said implicit = 0)";
    } else if ((s.flags & wire::kReadCheckpoint) && (s.flags & wire::kWindowComplete)) {
      problem = "Step both completes the window and asks to read the checkpoint";
    }
    std::map<std::string, std::vector<double>> fields;
    for (auto& f : s.fields) {
      if (!problem.empty()) break;
      const wire::FieldSpec* spec = find_spec(welcome.reads, f.name);
      if (!spec) {
        problem =
            "Step carries field " + backticked(f.name) + ", which this participant does not read";
      } else if (fields.count(f.name)) {
        problem = "Step carries field " + backticked(f.name) + " twice";
      } else if (f.components != spec->components || f.values.size() != expected_size(*spec)) {
        problem = "Step carries field " + backticked(f.name) + " with " +
                  std::to_string(f.values.size()) + " values of " + std::to_string(f.components) +
                  " components; expected " + std::to_string(expected_size(*spec)) + " of " +
                  std::to_string(spec->components);
      } else {
        fields.emplace(f.name, std::move(f.values));
      }
    }
    if (problem.empty() && (s.flags & wire::kOngoing))
      for (const auto& r : welcome.reads)
        if (!fields.count(r.name)) {
          problem = "Step for window " + std::to_string(s.window) + " lacks read field " +
                    backticked(r.name);
          break;
        }
    if (!problem.empty())
      fail_comm(who() + ": protocol violation by the coupler: " + problem, true,
                wire::ErrorCode::FieldMismatch);
    for (auto& [name, values] : fields) received[name] = std::move(values);
    s.fields.clear();
    step = std::move(s);
    step_arrived = Clock::now();
  }

  void wait_step(const char* request) {
    apply_step(expect<wire::Step>(receive(request, "Step"), request, "Step"));
  }
};

Participant::Options Participant::from_environment(const std::string& name) {
  auto need = [&](const char* var) {
    const char* v = std::getenv(var);
    if (!v || !*v)
      throw ConfigError("environment variable " + std::string(var) + " is not set: participant " +
                        backticked(name) +
                        " is meant to be started by `fsi run`, which sets PARTITA_ENDPOINT and "
                        "PARTITA_TOKEN (set them by hand to start it yourself)");
    return std::string(v);
  };
  Options o;
  o.name = name;
  o.endpoint = need("PARTITA_ENDPOINT");
  o.token = need("PARTITA_TOKEN");
  if (const char* t = std::getenv("PARTITA_TIMEOUT"); t && *t) {
    const std::string s(t);
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v) || v <= 0)
      throw ConfigError("environment variable PARTITA_TIMEOUT is `" + s +
                        "`; expected a positive number of seconds, e.g. 600");
    o.timeout_seconds = v;
  }
  return o;
}

Participant::Participant(Options options) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.opt = std::move(options);
  if (d.opt.name.empty()) throw ConfigError("Participant: the participant name is empty");
  if (d.opt.endpoint.empty())
    throw ConfigError("participant " + backticked(d.opt.name) + ": the coupler endpoint is empty");
  if (!(d.opt.timeout_seconds > 0) || !std::isfinite(d.opt.timeout_seconds))
    throw ConfigError("participant " + backticked(d.opt.name) + ": timeout of " +
                      format_seconds(d.opt.timeout_seconds) +
                      " s; expected a positive number of seconds");
  try {
    d.sock.set(zmq::sockopt::linger, kLingerMs);
    d.sock.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(std::min<std::size_t>(
                                             d.opt.max_message_bytes, INT64_MAX)));
    const double ms = std::min(d.opt.timeout_seconds * 1000.0, 2.0e9);
    d.sock.set(zmq::sockopt::sndtimeo, static_cast<int>(ms));
    d.sock.connect(d.opt.endpoint);
  } catch (const zmq::error_t& e) {
    throw CommunicationError("participant " + backticked(d.opt.name) +
                             ": cannot connect to the coupler at `" + d.opt.endpoint +
                             "`: " + e.what());
  }
}

Participant::~Participant() {
  Impl& d = *impl_;
  if (d.state == Impl::State::Joining || d.state == Impl::State::Running) {
    std::string text = d.who() + " stopped before finalize()";
    if (d.state == Impl::State::Running)
      text += " (during window " + std::to_string(d.step.window) + ", iteration " +
              std::to_string(d.step.iteration) + ")";
    d.send_error_quietly(wire::ErrorCode::ParticipantFailed, text);
  }
}

void Participant::add_mesh(const std::string& name, int dim, std::span<const double> coords) {
  Impl& d = *impl_;
  d.require_usable("add_mesh");
  if (d.state != Impl::State::Created)
    throw Error(d.who() + ": add_mesh(" + backticked(name) +
                ") after initialize(); declare every mesh before initialize()");
  if (name.empty()) throw Error(d.who() + ": add_mesh() with an empty mesh name");
  if (d.meshes.count(name)) throw Error(d.who() + ": mesh " + backticked(name) + " declared twice");
  if (dim < 1 || dim > 3)
    throw Error(d.who() + ": mesh " + backticked(name) + " has dim " + std::to_string(dim) +
                " (accepted: 1, 2, 3)");
  if (coords.empty() || coords.size() % static_cast<std::size_t>(dim) != 0)
    throw Error(d.who() + ": mesh " + backticked(name) + " has " + std::to_string(coords.size()) +
                " coordinates; expected a positive multiple of dim " + std::to_string(dim) +
                " (point-major: x0 y0 x1 y1 ...)");
  for (std::size_t i = 0; i < coords.size(); ++i)
    if (!std::isfinite(coords[i]))
      throw Error(d.who() + ": mesh " + backticked(name) + " coordinate " + std::to_string(i) +
                  " (point " + std::to_string(i / static_cast<std::size_t>(dim)) +
                  ") is not finite");
  d.meshes[name] = Impl::Mesh{dim, std::vector<double>(coords.begin(), coords.end())};
  d.mesh_order.push_back(name);
}

void Participant::set_mesh_cells(const std::string& name, int vertices_per_cell,
                                 std::span<const std::uint32_t> indices) {
  Impl& d = *impl_;
  d.require_usable("set_mesh_cells");
  if (d.state != Impl::State::Created)
    throw Error(d.who() + ": set_mesh_cells(" + backticked(name) +
                ") after initialize(); give the cells before initialize()");
  const auto it = d.meshes.find(name);
  if (it == d.meshes.end())
    throw Error(d.who() + ": set_mesh_cells(" + backticked(name) +
                ") before add_mesh() of that mesh; declare the mesh first");
  Impl::Mesh& m = it->second;
  const bool fits = (vertices_per_cell == 2 && m.dim == 2) || (vertices_per_cell == 3 && m.dim == 3);
  if (!fits)
    throw Error(d.who() + ": mesh " + backticked(name) + " of dim " + std::to_string(m.dim) +
                " takes cells of " + (m.dim == 3 ? "3 vertices (triangles)" : "2 vertices (segments)") +
                ", not " + std::to_string(vertices_per_cell));
  if (indices.empty() || indices.size() % static_cast<std::size_t>(vertices_per_cell) != 0)
    throw Error(d.who() + ": mesh " + backticked(name) + " cells: " +
                std::to_string(indices.size()) + " indices, expected a positive multiple of " +
                std::to_string(vertices_per_cell));
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= m.points())
      throw Error(d.who() + ": mesh " + backticked(name) + " cell index #" + std::to_string(i) +
                  " is " + std::to_string(indices[i]) + ", but the mesh has " +
                  std::to_string(m.points()) + " points (indices start at 0)");
  m.cell_vertices = static_cast<std::uint32_t>(vertices_per_cell);
  m.cells.assign(indices.begin(), indices.end());
}

void Participant::initialize() {
  Impl& d = *impl_;
  d.require_usable("initialize");
  if (d.state != Impl::State::Created) throw Error(d.who() + ": initialize() called twice");
  if (d.meshes.empty())
    throw Error(d.who() + ": initialize() before any add_mesh(); declare the interface meshes");

  wire::Hello hello{d.opt.name, d.opt.token, {}, d.restartable ? wire::kCanSaveState : 0u};
  for (const auto& name : d.mesh_order) {
    const auto& m = d.meshes.at(name);
    hello.meshes.push_back(
        {name, static_cast<std::uint32_t>(m.dim), m.coords, m.cell_vertices, m.cells});
  }
  d.send(hello);
  d.state = Impl::State::Joining;
  d.welcome = d.expect<wire::Welcome>(d.receive("Hello", "Welcome"), "Hello", "Welcome");
  d.check_welcome();

  // The initial values written before initialize() can only be checked now that the Welcome
  // says which fields this participant writes.
  const auto names = names_of(d.welcome.writes);
  for (const auto& [field, values] : d.written) {
    const std::string problem = d.write_problem(field, values.size());
    if (!problem.empty()) d.fail_user(wire::ErrorCode::FieldMismatch, problem);
  }
  for (const auto& s : d.welcome.writes)
    if (!d.written.count(s.name))
      d.fail_user(wire::ErrorCode::FieldMismatch,
                  d.who() + ": field " + backticked(s.name) +
                      " has not been written before initialize(); call write(\"" + s.name +
                      "\", values) with " + std::to_string(d.expected_size(s)) +
                      " initial values first (this participant writes " + join_quoted(names) + ")");
  d.send_with_fields(wire::Initial{});
  d.wait_step("Initial");
  d.state = Impl::State::Running;
}

bool Participant::ongoing() const {
  return impl_->state == Impl::State::Running && (impl_->step.flags & wire::kOngoing);
}
bool Participant::window_complete() const { return impl_->step.flags & wire::kWindowComplete; }
bool Participant::requires_writing_checkpoint() const {
  return impl_->step.flags & wire::kWriteCheckpoint;
}
bool Participant::requires_reading_checkpoint() const {
  return impl_->step.flags & wire::kReadCheckpoint;
}
double Participant::window_size() const { return impl_->welcome.window_size; }
double Participant::time() const { return impl_->step.time; }
std::uint64_t Participant::window() const { return impl_->step.window; }
std::uint32_t Participant::iteration() const { return impl_->step.iteration; }

void Participant::write(const std::string& field, std::span<const double> values) {
  Impl& d = *impl_;
  d.require_usable("write");
  if (d.state == Impl::State::Running) {
    const std::string problem = d.write_problem(field, values.size());
    if (!problem.empty()) throw Error(problem);
  } else if (field.empty()) {
    throw Error(d.who() + ": write() with an empty field name");
  }
  auto& dst = d.written[field];
  dst.assign(values.begin(), values.end());
}

std::span<const double> Participant::read(const std::string& field) const {
  const Impl& d = *impl_;
  d.require_running("read");
  const auto it = d.received.find(field);
  if (it == d.received.end()) {
    const auto names = names_of(d.welcome.reads);
    throw Error(d.who() + ": read() of field " + backticked(field) +
                ", which this participant does not read; it reads " + accepted(names) +
                did_you_mean(field, names));
  }
  return it->second;
}

void Participant::read(const std::string& field, std::span<double> out) const {
  const auto values = read(field);
  if (out.size() != values.size())
    throw Error(impl_->who() + ": read() of field " + backticked(field) + " into " +
                std::to_string(out.size()) + " values; it has " + std::to_string(values.size()));
  std::copy(values.begin(), values.end(), out.begin());
}

const std::vector<wire::FieldSpec>& Participant::reads() const { return impl_->welcome.reads; }
const std::vector<wire::FieldSpec>& Participant::writes() const { return impl_->welcome.writes; }

void Participant::advance(double dt) {
  Impl& d = *impl_;
  d.require_running("advance");
  if (!(d.step.flags & wire::kOngoing))
    throw Error(d.who() +
                ": advance() after the last window (ongoing() is false); call "
                "finalize()");
  const double w = d.welcome.window_size;
  if (!std::isfinite(dt) || std::abs(dt - w) > 1e-9 * w)
    throw Error(d.who() + ": advance(" + format_seconds(dt) + " s) but the coupling window is " +
                format_seconds(w) + " s; advance by window_size() (the protocol has no subcycling)");
  wire::Advance a;
  if (d.step.flags & wire::kSaveState) {
    if (!d.saved)
      d.fail_user(wire::ErrorCode::ParticipantFailed,
                  d.who() + ": advance() in window " + std::to_string(d.step.window) +
                      " without save_state(): the coupler asked for a restart checkpoint "
                      "(requires_saving_state()); call save_state(blob) first");
    a.has_state = 1;
    a.state = std::move(*d.saved);
    d.saved.reset();
  }
  a.dt = dt;
  a.compute_seconds = std::chrono::duration<double>(Clock::now() - d.step_arrived).count();
  d.send_with_fields(std::move(a));
  d.wait_step("Advance");
}

void Participant::declare_restartable() {
  Impl& d = *impl_;
  d.require_usable("declare_restartable");
  if (d.state != Impl::State::Created)
    throw Error(d.who() + ": declare_restartable() after initialize(); call it before");
  d.restartable = true;
}

bool Participant::requires_saving_state() const {
  return impl_->state == Impl::State::Running && (impl_->step.flags & wire::kSaveState);
}

void Participant::save_state(std::span<const std::uint8_t> blob) {
  Impl& d = *impl_;
  d.require_running("save_state");
  if (!(d.step.flags & wire::kSaveState))
    throw Error(d.who() + ": save_state() in window " + std::to_string(d.step.window) +
                ", iteration " + std::to_string(d.step.iteration) +
                " but the coupler did not ask for it; call it only when requires_saving_state()");
  d.saved.emplace(blob.begin(), blob.end());
}

bool Participant::restarted() const {
  return impl_->state != Impl::State::Created && impl_->welcome.restarted != 0;
}

std::span<const std::uint8_t> Participant::restored_state() const {
  const Impl& d = *impl_;
  d.require_running("restored_state");
  if (!d.welcome.restarted)
    throw Error(d.who() + ": restored_state() in a run that did not restart (restarted() is "
                          "false); there is no saved state");
  return d.welcome.state;
}

void Participant::finalize() {
  Impl& d = *impl_;
  d.require_running("finalize");
  if (d.step.flags & wire::kOngoing)
    d.fail_user(wire::ErrorCode::ParticipantFailed,
                d.who() + ": finalize() during window " + std::to_string(d.step.window) +
                    " while the coupler expects more windows; call advance() until ongoing() is "
                    "false, or report_error() to stop the run");
  d.send(wire::Finalize{});
  d.expect<wire::Bye>(d.receive("Finalize", "Bye"), "Finalize", "Bye");
  d.state = Impl::State::Finished;
}

void Participant::report_error(const std::string& what) noexcept {
  Impl& d = *impl_;
  if (d.state == Impl::State::Failed || d.state == Impl::State::Finished) return;
  if (d.state == Impl::State::Created) {
    // The coupler only believes an Error from a peer that proved the token, so a participant
    // failing before its handshake introduces itself first (no meshes), then reports.
    try {
      d.send(wire::Hello{d.opt.name, d.opt.token, {}});
    } catch (...) {
      // Unreachable coupler: the Error below fails the same way and the caller's exit says why.
    }
  }
  d.send_error_quietly(wire::ErrorCode::ParticipantFailed, what);
  d.state = Impl::State::Failed;
  try {
    d.failure = "report_error(): " + what;
  } catch (...) {
    // Out of memory while recording the reason: the state alone still blocks further calls.
  }
}

int run_participant(const std::string& name, const std::string& program,
                    const std::function<int(Participant&)>& body) {
  std::unique_ptr<Participant> participant;
  // The exit status says what kind of failure it was (partita/common/exit_status.hpp): fsi
  // reports a participant's bad settings (2) as a case error, not as a failed process.
  auto fail = [&](const std::string& what, const std::exception& e) {
    std::cerr << program << ": " << what << "\n";
    if (participant) participant->report_error(what);
    return exit_status::of(e);
  };
  try {
    participant = std::make_unique<Participant>(Participant::from_environment(name));
    return body(*participant);
  } catch (const Error& e) {
    return fail(e.what(), e);
  } catch (const std::exception& e) {  // a bug, not a user error: still stop the run cleanly
    return fail(std::string("internal error: ") + e.what(), e);
  }
}

}  // namespace partita
