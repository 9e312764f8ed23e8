#include "coupler/output/branch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"

namespace partita::coupler {

namespace fs = std::filesystem;

namespace {

// "dotted.key" -> value text of a table as Config::to_toml() prints it (toml++): section headers
// [a.b] name the keys below them, the n-th [[a]] is a.n. Good enough to name the settings two
// tables differ in; whether they differ at all is decided by the hashes and these maps together.
using Flat = std::map<std::string, std::string>;
Flat flatten(const std::string& toml) {
  Flat out;
  std::map<std::string, int> arrays;
  std::string section, last, line;
  std::istringstream in(toml);
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    line = line.substr(b);
    const auto eq = line.find(" = ");
    if (line.rfind("[[", 0) == 0 && eq == std::string::npos) {
      const std::string name = line.substr(2, line.find("]]") - 2);
      section = name + "." + std::to_string(arrays[name]++);
    } else if (line[0] == '[' && line.back() == ']' && eq == std::string::npos) {
      section = line.substr(1, line.size() - 2);
    } else if (eq == std::string::npos) {
      if (!last.empty()) out[last] += " " + line;  // a value printed over several lines
    } else {
      last = (section.empty() ? "" : section + ".") + line.substr(0, eq);
      out[last] = line.substr(eq + 3);
    }
  }
  return out;
}

bool in_scope(const std::string& key, const std::vector<std::string>& scope) {
  for (const auto& s : scope) {
    if (key == s || key.rfind(s + ".", 0) == 0) return true;
  }
  return false;
}

// A number as TOML prints it (17 digits: 1.0000000000000001e-05) shown as a person wrote it.
std::string shown(const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size()) return v;
  std::ostringstream os;
  os << std::setprecision(15) << d;
  return os.str();
}

// The keys (under `prefix`, within `scope`; all when empty) whose values differ, each as
// "`prefix.key` = there (the checkpoint's run), here (this case)".
std::vector<std::string> differences(const Flat& there, const Flat& here, const std::string& prefix,
                                     const std::vector<std::string>& scope = {}) {
  std::set<std::string> keys;
  for (const auto& [k, v] : there) keys.insert(k);
  for (const auto& [k, v] : here) keys.insert(k);
  std::vector<std::string> out;
  for (const auto& k : keys) {
    if (!scope.empty() && !in_scope(k, scope)) continue;
    const auto a = there.find(k), b = here.find(k);
    const std::string va = a == there.end() ? "not set" : a->second;
    const std::string vb = b == here.end() ? "not set" : b->second;
    if (va == vb) continue;
    // 10000.0 and 10000 are different text (and hashes): then show them as they are.
    const bool plain = shown(va) != shown(vb);
    out.push_back("`" + prefix + k + "` (" + (plain ? shown(va) : va) + " there, " +
                  (plain ? shown(vb) : vb) + " here)");
  }
  return out;
}

std::string listed(const std::vector<std::string>& items, std::size_t most = 4) {
  std::string s;
  for (std::size_t i = 0; i < items.size() && i < most; ++i) s += (i ? ", " : "") + items[i];
  if (items.size() > most) s += " and " + std::to_string(items.size() - most) + " more";
  return s;
}

// One exchanged field as the iterated vector's layout and the state's sizes depend on it.
using Exchange = std::tuple<std::string, std::string, std::string, long long>;
std::vector<Exchange> exchanges_of(const Config& coupling) {
  std::vector<Exchange> out;
  for (const auto& e : coupling.tables("exchange")) {
    out.emplace_back(e.string("field", ""), e.string("from", ""), e.string("to", ""),
                     e.integer("components", 1));
  }
  return out;
}
std::string exchange_text(const std::vector<Exchange>& xs) {
  std::vector<std::string> items;
  for (const auto& [field, from, to, n] : xs) {
    items.push_back("`" + field + "` (" + from + " -> " + to + ", " + std::to_string(n) +
                    (n == 1 ? " component)" : " components)"));
  }
  return items.empty() ? "none" : listed(items, items.size());
}

std::string number_text(double v) {
  std::ostringstream os;
  os << std::setprecision(12) << v;
  return os.str();
}

fs::path resolve(const fs::path& from) {
  std::error_code ec;
  if (fs::is_directory(from, ec)) {
    const auto latest = latest_checkpoint(from);
    if (!latest) {
      throw CheckpointError("cannot branch from " + from.string() + ": it holds no checkpoint " +
                            "(no file " + (from / "checkpoints" / "w<N>.h5").string() +
                            "). Give a checkpoint file or a run folder of a run made with "
                            "run.checkpoint_interval set.");
    }
    return fs::canonical(*latest);
  }
  if (!fs::is_regular_file(from, ec)) {
    throw CheckpointError("cannot branch from " + from.string() + ": no such checkpoint file or " +
                          "run folder (give RUN_DIR/checkpoints/w<N>.h5, or RUN_DIR for its "
                          "newest checkpoint).");
  }
  return fs::canonical(from);
}

// The refusal when the state hashes differ: name the settings that differ.
[[noreturn]] void refuse_other_state(const std::string& refuse, const CheckpointHeader& h,
                                     const CaseSpec& spec) {
  const double there = h.time / static_cast<double>(h.window);
  // time = window * window_size: one rounding each way, far below 1e-12 relative.
  if (std::abs(there - spec.window_size) > 1e-12 * spec.window_size) {
    throw CheckpointError(
        refuse + "its run has run.window_size = " + number_text(there) +
        " s (t = " + number_text(h.time) + " s at window " + std::to_string(h.window) + "), " +
        spec.file.string() + " has " + number_text(spec.window_size) +
        " s. A branch continues that run's physical state, and its window size is part of it "
        "(the participants' time steps): set it back (--set run.window_size=" +
        number_text(there) + "), or start a fresh run of this case.");
  }
  const auto diff =
      differences(flatten(h.participants_toml), flatten(spec.root.table("participants").to_toml()),
                  "participants.");
  if (diff.empty()) {
    throw CheckpointError(refuse + "its run's state hash (" + h.state_hash + ") is not that of " +
                          spec.file.string() + " (" + state_hash(spec) +
                          "): run.window_size or a [participants.*] table differs. Set them as "
                          "they were in the checkpoint's run, or start a fresh run.");
  }
  throw CheckpointError(refuse + "its run's participants differ from this case's: " + listed(diff) +
                        ". A branch continues that run's physical state, so " +
                        "run.window_size and every [participants.*] table must be the same; " +
                        "only end_time, output_interval, checkpoint_interval and [coupling] may " +
                        "change. Set them back (--set KEY=VALUE), or start a fresh run.");
}

}  // namespace

Branch check_branch(const fs::path& from, const CaseSpec& spec) {
  Branch b;
  b.file = resolve(from);
  CheckpointHeader& h = b.header;
  b.checkpoint = verified_checkpoint(b.file, h, CheckpointUse::Branch);
  const std::string refuse = "cannot branch from checkpoint " + b.file.string() + ": ";
  if (h.format < 3 || h.state_hash.empty()) {
    throw CheckpointError(refuse + "it does not record the state it belongs to (no `state_hash`: " +
                          "checkpoint format " + std::to_string(h.format) + ", written before " +
                          "branching existed). `fsi run --restart` of its run still works; to " +
                          "branch, use a checkpoint of a newer run (run the case again with " +
                          "run.checkpoint_interval set).");
  }
  if (h.state_hash != state_hash(spec)) refuse_other_state(refuse, h, spec);
  if (spec.windows <= h.window) {
    const std::string later = number_text(h.time + spec.end_time);
    throw CheckpointError(refuse + "the case's end_time = " + number_text(spec.end_time) +
                          " s is not after the checkpoint's time, t = " + number_text(h.time) +
                          " s (window " + std::to_string(h.window) +
                          "), and a branch runs the windows after it. end_time is the time the "
                          "run ends at, not a duration: e.g. --set run.end_time=" + later +
                          " runs " + number_text(spec.end_time) + " s past the checkpoint.");
  }
  for (const auto& [name, p] : spec.participants) {
    if (!b.checkpoint.participants.count(name))
      throw CheckpointError(refuse + "it holds no state for participant `" + name + "`.");
  }
  for (const auto& [name, blob] : b.checkpoint.participants) {
    if (!spec.participants.count(name))
      throw CheckpointError(refuse + "it holds the state of participant `" + name + "`, which " +
                            spec.file.string() + " does not have.");
  }
  const Config source = Config::parse(h.coupling_toml, b.file.string() + " (coupling_toml)");
  const Config here = spec.root.table("coupling");
  auto sorted = [](std::vector<Exchange> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  const auto xs_there = exchanges_of(source), xs_here = exchanges_of(here);
  if (sorted(xs_there) != sorted(xs_here)) {
    throw CheckpointError(refuse + "its run exchanged " + exchange_text(xs_there) + "; " +
                          spec.file.string() + " exchanges " + exchange_text(xs_here) + ". The " +
                          "checkpoint holds the values of its fields only: keep the " +
                          "[[coupling.exchange]] fields, directions and components as they were.");
  }
  for (const auto& x : spec.exchanges) {
    if (!b.checkpoint.scheme.values.count(x.field))
      throw CheckpointError(refuse + "it holds no values of field `" + x.field + "`.");
  }

  // What carries over (docs/restart.md): the predictor history and scaling are vectors of the
  // iterated vector, whose layout the scheme kind, the order of the participants and of the
  // exchanges decide; the acceleration's memory also describes the fixed-point map, which the
  // mappings, the convergence measures and its own options shape.
  const Flat there = flatten(h.coupling_toml), now = flatten(here.to_toml());
  auto layout = differences(there, now, "coupling.", {"scheme", "first", "second"});
  if (xs_there != xs_here) layout.push_back("the order of the [[coupling.exchange]] tables");
  b.keep_predictor = layout.empty();
  b.predictor_reason = listed(layout);
  auto memory =
      differences(there, now, "coupling.",
                  {"scheme", "first", "second", "exchange", "convergence", "acceleration"});
  if (xs_there != xs_here) memory.push_back("the order of the [[coupling.exchange]] tables");
  b.keep_acceleration = memory.empty();
  b.acceleration_reason = listed(memory);
  return b;
}

std::vector<std::string> describe_branch(const Branch& b, const CaseSpec& spec) {
  const auto& h = b.header;
  std::vector<std::string> out;
  std::ostringstream os;
  os << "branch: starting from " << b.file.string() << " (start of window " << h.window
     << ", t = " << number_text(h.time) << " s) of a run of case `" << h.case_name
     << "` (case hash " << h.case_hash << "); coupling.csv, iterations.csv and interface.h5 "
     << "begin at window " << h.window;
  out.push_back(os.str());
  const std::string kind = b.checkpoint.scheme.acceleration_kind;
  const std::string now = spec.acceleration ? spec.acceleration->string("kind", "") : "";
  const std::string was = kind.empty() ? "none" : kind;
  if (b.keep_acceleration && kind.empty()) {
    out.push_back("branch: no acceleration, as in the checkpoint's run");
  } else if (b.keep_acceleration) {
    out.push_back("branch: acceleration state (" + kind +
                  ") restored: the scheme, exchanges, convergence measures and acceleration "
                  "settings are those of the checkpoint's run");
  } else if (now.empty() || now == "none") {
    out.push_back("branch: no acceleration (the checkpoint's run used " + was +
                  "): the settings differ in " + b.acceleration_reason);
  } else {
    out.push_back("branch: acceleration starts fresh (" + now + "; the checkpoint's run used " +
                  was + "): its settings differ in " + b.acceleration_reason);
  }
  out.push_back(b.keep_predictor
                    ? "branch: predictor history restored"
                    : "branch: predictor starts fresh from the checkpoint's values: the iterated "
                      "vector differs in " +
                          b.predictor_reason);
  return out;
}

SchemeState branch_state(const Branch& b, const CaseSpec& spec, const SchemeState& fresh) {
  SchemeState st = b.checkpoint.scheme;
  if (!b.keep_acceleration) {
    st.acceleration_kind = fresh.acceleration_kind;
    st.acceleration = fresh.acceleration;
  }
  if (!b.keep_predictor) {
    // The iterated vector as CouplingScheme lays it out (scheme.hpp): what the second
    // participant writes (serial), both outputs, the second's first (parallel); fields in
    // [[coupling.exchange]] order. Scaled per field by 1 / RMS, as run() scales a fresh run's
    // initial values.
    std::vector<const Eigen::VectorXd*> blocks;
    Eigen::Index n = 0;
    auto add_fields_of = [&](const std::string& who) {
      for (const auto& x : spec.exchanges) {
        if (x.from != who) continue;
        blocks.push_back(&st.values.at(x.field));
        n += blocks.back()->size();
      }
    };
    add_fields_of(spec.second);
    if (!is_serial(spec.scheme)) add_fields_of(spec.first);
    Eigen::VectorXd x(n), scale = Eigen::VectorXd::Ones(n);
    Eigen::Index at = 0;
    for (const auto* v : blocks) {
      x.segment(at, v->size()) = *v;
      const double rms = v->norm() / std::sqrt(static_cast<double>(v->size()));
      if (rms > 0) scale.segment(at, v->size()).setConstant(1.0 / rms);
      at += v->size();
    }
    st.predictor = {x};
    st.scale = scale;
  }
  st.windows = st.iterations = st.windows_not_converged = 0;
  st.max_iterations_in_a_window = 0;
  st.probe_amplification = 0;
  return st;
}

namespace {
std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

void write_branch_record(const fs::path& run_dir, const Branch& b) {
  const fs::path file = run_dir / "branched_from.toml";
  std::ofstream os(file);
  os << "# This run was branched from a checkpoint of another run (fsi run CASE --from).\n"
     << "checkpoint = " << toml_string(b.file.string()) << "\n"
     << "case_hash = " << toml_string(b.header.case_hash) << "\n"
     << "window = " << b.header.window << "\n"
     << std::setprecision(15) << "time = " << b.header.time << "\n";
  os.close();
  if (!os) throw Error("cannot write " + file.string() + " (disk full?)");
}

std::optional<BranchRecord> branch_record(const fs::path& run_dir) {
  const fs::path file = run_dir / "branched_from.toml";
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  const Config c = Config::load(file);
  BranchRecord r;
  r.checkpoint = c.string("checkpoint");
  r.case_hash = c.string("case_hash");
  r.window = static_cast<std::uint64_t>(c.integer("window", {.min = 1}));
  r.time = c.number("time");
  return r;
}

std::uint64_t first_window_of(const fs::path& run_dir) {
  const auto r = branch_record(run_dir);
  return r ? r->window : 0;
}

}  // namespace partita::coupler
