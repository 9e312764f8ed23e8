#include "coupler/config/case_spec.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "coupler/acceleration/acceleration.hpp"
#include "coupler/mapping/mapping.hpp"
#include "partita/common/error.hpp"
#include "partita/common/names.hpp"
#include "partita/common/printable.hpp"
#include "partita/common/strings.hpp"

namespace partita::coupler {

bool is_implicit(SchemeKind k) {
  return k == SchemeKind::SerialImplicit || k == SchemeKind::ParallelImplicit;
}
bool is_serial(SchemeKind k) {
  return k == SchemeKind::SerialExplicit || k == SchemeKind::SerialImplicit;
}
std::string to_string(SchemeKind k) {
  switch (k) {
    case SchemeKind::SerialExplicit: return "serial-explicit";
    case SchemeKind::ParallelExplicit: return "parallel-explicit";
    case SchemeKind::SerialImplicit: return "serial-implicit";
    case SchemeKind::ParallelImplicit: return "parallel-implicit";
  }
  return "?";
}

namespace {

const std::vector<std::string> kSchemes{"serial-explicit", "parallel-explicit", "serial-implicit",
                                        "parallel-implicit"};

SchemeKind scheme_from(const std::string& s) {
  if (s == "serial-explicit") return SchemeKind::SerialExplicit;
  if (s == "parallel-explicit") return SchemeKind::ParallelExplicit;
  if (s == "serial-implicit") return SchemeKind::SerialImplicit;
  return SchemeKind::ParallelImplicit;
}

std::string participant_name(const Config& c, const std::string& key,
                             const std::vector<std::string>& names) {
  return c.choice(key, names);
}

void parse_run(const Config& root, CaseSpec& spec) {
  const Config run = root.table("run");
  run.check_keys({"name", "window_size", "end_time", "output", "output_interval",
                  "checkpoint_interval", "max_windows"});
  // The run folder is <output>/<name>-<time>: the name must not leave `output`.
  std::string folder = spec.file.parent_path().filename().string();
  if (folder.empty()) folder = "case";  // a case given as text (tests, Config::parse)
  if (!run.has("name") && !name_problem(folder).empty()) {
    run.fail("name", "is not given, and the case folder's name " + printable(folder, Quote::backticks) +
                         ", its default, " + name_problem(folder) + ": give `run.name`; " +
                         name_rule() + ".");
  }
  spec.name = run.name("name", folder);
  spec.window_size = run.number("window_size", {.min = 0.0, .min_exclusive = true});
  spec.end_time = run.number("end_time", {.min = 0.0, .min_exclusive = true});
  const double n = spec.end_time / spec.window_size;
  // Every window costs a row in coupling.csv and iterations.csv, a progress line and, with
  // output_interval, interface.h5 data: a typo in window_size must not start a run of 1e12.
  const double max_windows = run.number("max_windows", kDefaultMaxWindows, {.min = 1, .max = 1e12});
  if (!(n <= max_windows)) {
    std::ostringstream os;
    os << "gives " << std::setprecision(6) << n << " windows of window_size = " << spec.window_size
       << " s; at most " << max_windows << " (`run.max_windows`, default " << kDefaultMaxWindows
       << "). Check window_size and end_time, or raise `run.max_windows` (up to 1e12) if the run "
          "really needs that many windows.";
    run.fail("end_time", os.str());
  }
  if (std::abs(n - std::round(n)) > 1e-9 * n) {
    run.fail("end_time", "must be a whole number of windows: end_time / window_size = " +
                             std::to_string(n) + ". Change end_time or window_size.");
  }
  spec.windows = static_cast<std::uint64_t>(std::llround(n));
  spec.output_interval = static_cast<std::uint64_t>(
      run.integer("output_interval", 1, {.min = 1, .max = 1e12}));
  spec.checkpoint_interval = static_cast<std::uint64_t>(
      run.integer("checkpoint_interval", 0, {.min = 0, .max = 1e12}));
  std::filesystem::path out = run.string("output", "runs");
  spec.output = out.is_relative() ? spec.file.parent_path() / out : out;
}

void parse_transport(const Config& root, CaseSpec& spec) {
  const auto t = root.optional_table("transport");
  if (!t) return;
  t->check_keys({"kind", "address", "port", "join_timeout", "response_timeout"});
  spec.transport = t->choice("kind", {"ipc", "tcp"}, "ipc") == "tcp" ? TransportKind::Tcp
                                                                     : TransportKind::Ipc;
  spec.address = t->string("address", "127.0.0.1");
  spec.port = static_cast<int>(t->integer("port", 0, {.min = 0.0, .max = 65535.0}));
  spec.join_timeout = t->number("join_timeout", CaseSpec::kDefaultJoinTimeout,
                                {.min = 0.0, .min_exclusive = true});
  spec.response_timeout = t->number("response_timeout", CaseSpec::kDefaultResponseTimeout,
                                    {.min = 0.0, .min_exclusive = true});
}

void parse_participants(const Config& root, CaseSpec& spec) {
  const Config ps = root.table("participants");
  const auto names = ps.keys();
  if (names.size() != 2) {
    throw ConfigError(spec.file.string() + ": `[participants]` must name exactly two " +
                      "participants (a fluid and a solid); found " +
                      std::to_string(names.size()) + ": " + join_quoted(names) + ".");
  }
  for (const auto& n : names) {
    // <run>/<name>.settings.toml, .log, .env: the name must not leave the run folder.
    if (const std::string why = name_problem(n); !why.empty()) {
      throw ConfigError(printable(spec.file.string()) + ": participant " +
                        printable(n, Quote::backticks) + " (a key of [participants]) " + why +
                        ": " + name_rule() + ".");
    }
    const Config p = ps.table(n);
    p.check_keys({"program", "args", "mesh", "settings", "launch"});
    ParticipantSpec s;
    s.name = n;
    s.external = p.choice("launch", {"fsi", "external"}, "fsi") == "external";
    s.program = s.external ? p.string("program", "") : p.string("program");
    s.args = p.strings("args", {});
    s.mesh = p.name("mesh");
    if (const auto st = p.optional_table("settings")) s.settings_toml = st->to_toml();
    spec.participants[n] = s;
  }
}

// The mapping keys of one [[coupling.exchange]] (docs/mapping.md). Without `mapping` the other
// keys are refused: they would silently do nothing.
MappingSpec parse_mapping(const Config& e) {
  MappingSpec m;
  if (!e.has("mapping")) {
    for (const char* k : {"constraint", "support_radius", "polynomial"}) {
      if (e.has(k))
        e.fail(k, "applies to a mapping only; add `mapping = \"...\"` (one of " +
                      join_quoted(mapping::method_names()) + ") or remove it.");
    }
    return m;
  }
  m.method = e.choice("mapping", mapping::method_names());
  m.constraint = e.choice("constraint", {"consistent", "conservative"}, "consistent");
  const bool rbf = m.method.rfind("rbf-", 0) == 0;
  if (e.has("support_radius") && m.method != "rbf-wendland-c2")
    e.fail("support_radius", "applies to mapping = \"rbf-wendland-c2\" only (here \"" + m.method +
                                 "\"); remove it.");
  m.support_radius = e.number("support_radius", 0.0, {.min = 0.0});
  if (e.has("polynomial") && !rbf)
    e.fail("polynomial", "applies to the RBF mappings only (here \"" + m.method +
                             "\"); remove it.");
  m.polynomial = e.boolean("polynomial", true);
  return m;
}

void parse_coupling(const Config& root, CaseSpec& spec) {
  const Config c = root.table("coupling");
  c.check_keys({"scheme", "first", "second", "max_iterations", "min_iterations",
                "on_max_iterations", "divergence_limit", "predictor", "stability_probe",
                "explicit_divergence", "exchange", "convergence", "acceleration"});
  spec.scheme = scheme_from(c.choice("scheme", kSchemes));
  std::vector<std::string> names;
  for (const auto& [n, p] : spec.participants) names.push_back(n);
  spec.first = participant_name(c, "first", names);
  spec.second = participant_name(c, "second", names);
  if (spec.first == spec.second) {
    c.fail("second", "must differ from `coupling.first`: a scheme couples two participants.");
  }
  const bool implicit = is_implicit(spec.scheme);
  spec.max_iterations = static_cast<int>(
      c.integer("max_iterations", implicit ? 50 : 1, {.min = 1.0, .max = 100000.0}));
  spec.min_iterations = static_cast<int>(c.integer(
      "min_iterations", 1, {.min = 1.0, .max = static_cast<double>(spec.max_iterations)}));
  // Keys of the other family of schemes are still validated (one case file serves a switch by
  // --set coupling.scheme=... and sweeps over schemes) and then reported unused, one note each,
  // never silently (the coupler logs spec.notes; fsi check prints them).
  const std::string scheme_name = to_string(spec.scheme);
  auto unused = [&](const char* key, const std::string& why) {
    if (c.has(key))
      spec.notes.push_back("note: `" + c.key_path(key) + "` is not used: " + scheme_name + " " +
                           why + ".");
  };
  if (!implicit) {
    const std::string why = "runs one pass per window (it applies to implicit schemes)";
    for (const char* key :
         {"max_iterations", "min_iterations", "on_max_iterations", "divergence_limit"})
      unused(key, why);
    spec.max_iterations = 1;
    spec.min_iterations = 1;
  }
  // "stop" by default: a window accepted unconverged is a result the user did not ask for.
  spec.on_max_iterations = c.choice("on_max_iterations", {"continue", "stop"}, "stop") ==
                                   "stop"
                               ? OnMaxIterations::Stop
                               : OnMaxIterations::Continue;
  // A growth factor: at or below 1 every non-monotone iteration (IQN-ILS takes such steps)
  // would count as divergence.
  spec.divergence_limit =
      c.number("divergence_limit", 1e3, {.min = 1.0, .min_exclusive = true});
  spec.predictor = c.choice("predictor", {"constant", "linear"}, "linear") == "linear"
                       ? PredictorKind::Linear
                       : PredictorKind::Constant;
  spec.stability_probe =
      static_cast<int>(c.integer("stability_probe", implicit ? 0 : 3, {.min = 0.0, .max = 50.0}));
  spec.stop_on_explicit_divergence =
      c.choice("explicit_divergence", {"stop", "warn"}, "stop") == "stop";
  if (implicit) {
    unused("explicit_divergence",
           "stops on divergence_limit (it applies to explicit schemes)");
    unused("stability_probe", "estimates the amplification from its own iterations, coupling.csv "
                              "(it applies to explicit schemes)");
    spec.stability_probe = 0;
  }

  for (const auto& e : c.tables("exchange")) {
    e.check_keys({"field", "from", "to", "components", "mapping", "constraint", "support_radius",
                  "polynomial"});
    ExchangeSpec x;
    x.field = e.name("field");
    x.from = participant_name(e, "from", names);
    x.to = participant_name(e, "to", names);
    if (x.from == x.to) e.fail("to", "a field is exchanged between two different participants.");
    x.components = static_cast<std::uint32_t>(e.integer("components", 1, {.min = 1, .max = 3}));
    x.mapping = parse_mapping(e);
    for (const auto& y : spec.exchanges) {
      if (y.field == x.field) e.fail("field", "is exchanged twice; each field has one writer.");
    }
    spec.exchanges.push_back(x);
  }
  if (spec.exchanges.empty()) {
    throw ConfigError(spec.file.string() + ": `[[coupling.exchange]]` is missing: name at least " +
                      "one field each participant sends, e.g.\n  [[coupling.exchange]]\n  " +
                      "field = \"pressure\"\n  from = \"fluid\"\n  to = \"solid\"");
  }
  for (const auto& who : {spec.first, spec.second}) {
    bool writes = false;
    for (const auto& x : spec.exchanges) writes = writes || x.from == who;
    if (!writes) {
      throw ConfigError(spec.file.string() + ": participant `" + who + "` sends no field: a " +
                        "coupled run needs a `[[coupling.exchange]]` with from = \"" + who + "\".");
    }
  }
  std::vector<std::string> fields;
  for (const auto& x : spec.exchanges) fields.push_back(x.field);
  for (const auto& m : c.tables("convergence")) {
    m.check_keys({"field", "kind", "limit"});
    ConvergenceSpec s;
    s.field = m.choice("field", fields);
    s.kind = m.choice("kind", {"relative", "absolute"}, "relative") == "relative"
                 ? ConvergenceKind::Relative
                 : ConvergenceKind::Absolute;
    s.limit = m.number("limit", {.min = 0.0, .min_exclusive = true});
    spec.convergence.push_back(s);
  }
  if (implicit && spec.convergence.empty()) {
    throw ConfigError(spec.file.string() + ": an implicit scheme needs `[[coupling.convergence]]` " +
                      "measures, e.g.\n  [[coupling.convergence]]\n  field = \"" + fields[0] +
                      "\"\n  kind = \"relative\"\n  limit = 1e-5");
  }
  if (auto a = c.optional_table("acceleration")) {
    make_acceleration(*a);  // validates the table now, before any process starts
    if (implicit) {
      spec.acceleration = a;
    } else {
      // Kept valid so one case file serves sweeps over schemes; said aloud, never silent.
      spec.notes.push_back("note: `coupling.acceleration` (kind = \"" + a->string("kind") +
                           "\") is not used: " + scheme_name +
                           " runs one pass per window (it applies to implicit schemes).");
    }
  }
}

}  // namespace

CaseSpec parse_case(const Config& root) {
  CaseSpec spec{.file = root.file(), .root = root};
  root.check_keys({"run", "transport", "participants", "coupling"});
  parse_run(root, spec);
  parse_transport(root, spec);
  parse_participants(root, spec);
  parse_coupling(root, spec);
  return spec;
}

namespace {
std::string fnv1a64_text(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::ostringstream hex;
  hex << std::hex << std::setw(16) << std::setfill('0') << h;
  return hex.str();
}

// Every [participants.<name>] table, in name order, as hashed by both hashes below.
std::string participants_text(const CaseSpec& spec) {
  std::ostringstream text;
  const Config ps = spec.root.table("participants");
  for (const auto& name : ps.keys()) {
    text << "[participants." << name << "]\n" << ps.table(name).to_toml() << "\n";
  }
  return text.str();
}
}  // namespace

std::string coupling_hash(const CaseSpec& spec) {
  std::ostringstream text;
  text << std::setprecision(17) << "window_size=" << spec.window_size << "\nend_time="
       << spec.end_time << "\noutput_interval=" << spec.output_interval << "\n[coupling]\n"
       << spec.root.table("coupling").to_toml() << "\n" << participants_text(spec);
  return fnv1a64_text(text.str());
}

std::string state_hash(const CaseSpec& spec) {
  std::ostringstream text;
  text << std::setprecision(17) << "window_size=" << spec.window_size << "\n"
       << participants_text(spec);
  return fnv1a64_text(text.str());
}

CaseSpec load_case(const std::filesystem::path& path) {
  std::filesystem::path file = path;
  if (std::filesystem::is_directory(path)) file = path / "case.toml";
  return parse_case(Config::load(file));
}

}  // namespace partita::coupler
