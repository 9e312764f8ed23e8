// partita-coupler: the coupler process. Started by `fsi run` (launcher/), never by hand:
//   partita-coupler <case.toml> <run folder> [--restart <checkpoint.h5> | --from <checkpoint.h5>]
// (--restart continues the run in the folder; --from starts this new run from another run's
// checkpoint, coupler/output/branch.hpp)
// with PARTITA_ENDPOINT, PARTITA_TOKEN and optionally PARTITA_PROGRESS_FD in the environment.
// Exit status from the shared table (partita/common/exit_status.hpp): 0 success, 2 bad case or
// checkpoint, 3 coupling failed numerically, 4 communication failure, 5 an output that cannot be
// written, 6 out of memory, 128 + N stopped by signal N, 1 anything else. Whatever happens but
// SIGKILL, <run>/summary.json says how the run ended (after a SIGKILL, fsi writes it).
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstring>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "coupler/acceleration/acceleration.hpp"
#include "coupler/config/case_spec.hpp"
#include "coupler/output/branch.hpp"
#include "coupler/output/checkpoint.hpp"
#include "coupler/output/run_output.hpp"
#include "coupler/scheme/mapped_link.hpp"
#include "coupler/scheme/scheme.hpp"
#include "coupler/transport/hub.hpp"
#include "partita/common/error.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/common/version.hpp"

using namespace partita;
using namespace partita::coupler;

namespace {

volatile sig_atomic_t g_signal = 0;
void on_signal(int s) { g_signal = s; }

std::string env_or_throw(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) {
    throw Error(std::string("environment variable ") + name +
                " is not set: the coupler is started by `fsi run`, which sets it.");
  }
  return v;
}

// JSON has no NaN or infinity: such values (a participant's bad timing report) become null.
nlohmann::ordered_json num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

struct Summary {
  std::string status = "failed";
  std::string error;
  // Copied from the case (the case itself lives only inside run()).
  std::string case_name, scheme;
  double window_size = 0;
  std::uint64_t windows_planned = 0;
  std::string acceleration = "none";
  SchemeTotals totals;
  HubStats hub;
  double wall_seconds = 0;     // the whole coupler process, start-up included
  double startup_seconds = 0;  // until every participant has joined and sent initial data
  double loop_seconds = 0;     // the time-window loop alone
  double loop_wait_seconds = 0;  // of which blocked waiting for participants
  std::uint64_t restarted_from = 0;  // the checkpoint's window, 0 for a fresh run
  std::optional<BranchRecord> branched_from;  // a run started from another run's checkpoint
  std::vector<std::string> mappings;  // "field: method, constraint, n -> m points"
  double mapping_setup_seconds = 0;   // computing the mappings, once
  double mapping_seconds = 0;         // applying them, every iteration (part of coupler_seconds)

  // summary.json, built and escaped by nlohmann/json (keys in this order; a peer's text with
  // bytes that are not UTF-8 gets U+FFFD for them).
  void write(const std::filesystem::path& file) const {
    nlohmann::ordered_json j;
    j["status"] = status;
    j["partita_version"] = std::string(version());
    j["partita_revision"] = std::string(revision());
    j["error"] = error;
    j["case"] = case_name;
    j["scheme"] = scheme;
    j["window_size"] = num(window_size);
    j["windows_planned"] = windows_planned;
    j["restarted_from_window"] = restarted_from;
    if (branched_from) {
      j["branched_from"] = {{"checkpoint", branched_from->checkpoint.string()},
                            {"case_hash", branched_from->case_hash},
                            {"window", branched_from->window},
                            {"time", num(branched_from->time)}};
    } else {
      j["branched_from"] = nullptr;
    }
    j["acceleration"] = acceleration;
    j["windows"] = totals.windows;
    j["iterations"] = totals.iterations;
    j["mean_iterations"] =
        totals.windows ? static_cast<double>(totals.iterations) / totals.windows : 0.0;
    j["max_iterations_in_a_window"] = totals.max_iterations_in_a_window;
    j["windows_not_converged"] = totals.windows_not_converged;
    j["probe_amplification"] = num(totals.probe_amplification);
    // Wall time split. Participants report the time they spent solving; the coupler measures
    // how long it waited for them. For serial schemes waiting = solving + communication.
    double compute = 0;
    nlohmann::ordered_json parts = nlohmann::ordered_json::object();
    for (const auto& [name, p] : totals.participants) {
      parts[name] = {{"compute_seconds", num(p.compute_seconds)}, {"solves", p.solves}};
      compute += p.compute_seconds;
    }
    j["participants"] = parts;
    // The split is over the window loop: start-up (process launch, handshake) is reported
    // apart, since it does not grow with the run.
    j["wall_seconds"] = num(wall_seconds);
    j["startup_seconds"] = num(startup_seconds);
    j["loop_seconds"] = num(loop_seconds);
    j["coupler_seconds"] = num(loop_seconds - loop_wait_seconds);
    j["mapping_seconds"] = num(mapping_seconds);
    j["mapping_setup_seconds"] = num(mapping_setup_seconds);
    j["mappings"] = mappings;
    j["wait_seconds"] = num(loop_wait_seconds);
    j["communication_seconds"] = num(std::max(0.0, loop_wait_seconds - compute));
    j["outside_solvers_fraction"] =
        num(loop_seconds > 0 ? std::max(0.0, loop_seconds - compute) / loop_seconds : 0.0);
    j["messages"] = hub.messages_sent + hub.messages_received;
    j["bytes"] = hub.bytes_sent + hub.bytes_received;
    // Frames from peers that never proved the token, and the log lines about them held back.
    j["unjoined_frames"] = hub.unjoined_frames;
    j["unjoined_lines_suppressed"] = hub.unjoined_lines_suppressed;
    std::ofstream os(file);
    os << j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
  }
};

enum class Start { Fresh, Restart, Branch };

int run(const std::filesystem::path& case_file, const std::filesystem::path& run_dir,
        Start start, const std::filesystem::path& checkpoint_file, Summary& summary) {
  const auto t0 = std::chrono::steady_clock::now();
  const CaseSpec spec = load_case(case_file);
  summary.case_name = spec.name;
  summary.scheme = to_string(spec.scheme);
  summary.window_size = spec.window_size;
  summary.windows_planned = spec.windows;
  // A restart: the launcher has checked the checkpoint (check_restart) before anything was
  // written; it is read again here, and its case hash compared once more.
  std::optional<Checkpoint> restart;
  const std::filesystem::path& restart_file = checkpoint_file;
  if (start == Start::Restart) {
    CheckpointHeader h;
    restart = read_checkpoint(restart_file, h);
    if (h.case_hash != coupling_hash(spec) || h.protocol != wire::kVersion) {
      throw ConfigError("checkpoint " + restart_file.string() + " was not written by this case " +
                        "and protocol version: use `fsi run --restart RUN_DIR`, which checks it.");
    }
    summary.restarted_from = h.window;
    for (const auto& [name, p] : spec.participants) {
      if (!restart->participants.count(name))
        throw ConfigError("checkpoint " + restart_file.string() + " holds no state for participant `" +
                          name + "`.");
    }
  }
  // A branch: the launcher has run the same checks (check_branch) before it made the folder.
  std::optional<Branch> branch;
  if (start == Start::Branch) branch = check_branch(checkpoint_file, spec);
  summary.branched_from = branch_record(run_dir);
  // The participants' blobs, handed over in their Welcome (restarted = 1) either way.
  const Checkpoint* resumed = restart ? &*restart : branch ? &branch->checkpoint : nullptr;
  int progress_fd = -1;
  if (const char* fd = std::getenv("PARTITA_PROGRESS_FD")) progress_fd = std::atoi(fd);

  std::ofstream events(run_dir / "coupler.events", std::ios::app);
  Hub::Options ho;
  ho.endpoint = env_or_throw("PARTITA_ENDPOINT");
  ho.token = env_or_throw("PARTITA_TOKEN");
  ho.join_timeout_seconds = spec.join_timeout;
  ho.response_timeout_seconds = spec.response_timeout;
  ho.interrupted = [] { return g_signal != 0; };
  ho.log = [&](const std::string& line) {
    std::cerr << "hub: " << line << std::endl;
    events << "hub: " << line << std::endl;
    // A warning (every network interface, a socket folder open to others) is for the user at
    // the terminal, not only for the log: fsi prints `warn` lines on its stderr.
    if (progress_fd >= 0 && line.find("warning: ") != std::string::npos) {
      std::string msg = "warn " + line + "\n";
      [[maybe_unused]] auto n = ::write(progress_fd, msg.data(), msg.size());
    }
  };
  Hub hub(ho, {spec.first, spec.second});
  if (progress_fd >= 0) {
    // The launcher starts the participants once it knows where to send them (tcp port 0 is
    // resolved by the bind).
    const std::string line = "endpoint " + hub.endpoint() + "\n";
    [[maybe_unused]] auto n = ::write(progress_fd, line.data(), line.size());
  }
  try {
    const auto hellos = hub.join();
    // Restart checkpoints need every participant's state: refuse one that cannot give it now,
    // not at the first checkpoint window.
    if (spec.checkpoint_interval > 0 || resumed) {
      std::vector<std::string> unable;
      for (const auto& [name, p] : spec.participants) {
        if (!(hellos.at(name).capabilities & wire::kCanSaveState))
          unable.push_back("`" + name + "` (program `" + p.program + "`)");
      }
      if (!unable.empty()) {
        const bool one = unable.size() == 1;
        const std::string who = (one ? "participant " : "participants ") + unable[0] +
                                (one ? "" : " and " + unable[1]);
        const std::string why = " (" + std::string(one ? "its Hello does" : "their Hellos do") +
                                " not declare the CanSaveState capability of protocol 2)";
        throw ConfigError(
            resumed ? std::string(restart ? "cannot restart: " : "cannot branch: ") + who +
                          " cannot restore a saved state" + why + "."
                    : spec.file.string() + ": `run.checkpoint_interval` = " +
                          std::to_string(spec.checkpoint_interval) +
                          " asks for restart checkpoints, but " + who + " cannot save " +
                          (one ? "its" : "their") + " state" + why +
                          ". Set run.checkpoint_interval = 0, or use participants that support "
                          "restart.");
      }
    }

    // Meshes: each participant declares the one the case names.
    std::map<std::string, InterfaceMesh> meshes;
    for (const auto& [name, p] : spec.participants) {
      const auto& hello = hellos.at(name);
      const wire::MeshDecl* m = nullptr;
      for (const auto& d : hello.meshes) {
        if (d.name == p.mesh) m = &d;
      }
      if (!m) {
        std::string have;
        for (const auto& d : hello.meshes) have += (have.empty() ? "`" : ", `") + d.name + "`";
        throw ConfigError(spec.file.string() + ": `participants." + name + ".mesh` = \"" + p.mesh +
                          "\", but participant `" + name + "` declared " +
                          (have.empty() ? "no mesh" : "the meshes " + have) + ".");
      }
      if (m->coords.empty()) {
        throw ConfigError("participant `" + name + "` declared mesh `" + p.mesh +
                          "` with no points: an interface needs at least one.");
      }
      meshes[name] = InterfaceMesh{static_cast<int>(m->dim), m->coords,
                                   static_cast<int>(m->cell_vertices), m->cells};
    }
    // Each field lives on its writer's points; the reader's link maps it (docs/mapping.md).
    const auto map_start = std::chrono::steady_clock::now();
    const MappingPlan plan = plan_mappings(spec, meshes);
    summary.mapping_setup_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - map_start).count();
    for (const auto& [reader, fields] : plan) {
      for (const auto& [field, m] : fields) {
        summary.mappings.push_back(field + ": " + mapping::to_string(m->options().method) + ", " +
                                   mapping::to_string(m->options().constraint) + ", " +
                                   std::to_string(m->from_points()) + " -> " +
                                   std::to_string(m->to_points()) + " points");
      }
    }
    std::map<std::string, Eigen::Index> sizes;
    for (const auto& x : spec.exchanges) {
      sizes[x.field] = static_cast<Eigen::Index>(meshes.at(x.from).points() * x.components);
    }
    for (const auto& [name, p] : spec.participants) {
      wire::Welcome w;
      w.window_size = spec.window_size;
      w.end_time = spec.end_time;
      w.windows = spec.windows;
      w.implicit = is_implicit(spec.scheme) || spec.stability_probe > 0 ? 1 : 0;
      for (const auto& x : spec.exchanges) {
        if (x.to == name) w.reads.push_back({x.field, p.mesh, x.components});
        if (x.from == name) w.writes.push_back({x.field, p.mesh, x.components});
      }
      if (resumed) {
        w.restarted = 1;
        w.state = resumed->participants.at(name);
      }
      hub.welcome(name, w);
    }
    FieldMap initial;
    for (const auto& [name, p] : spec.participants) {
      const wire::Initial init = hub.collect_initial(name);
      for (const auto& x : spec.exchanges) {
        if (x.from != name) continue;
        bool found = false;
        for (const auto& f : init.fields) {
          if (f.name != x.field) continue;
          if (f.values.size() != static_cast<std::size_t>(sizes.at(x.field))) {
            throw CommunicationError("participant `" + name + "` gave " +
                                     std::to_string(f.values.size()) + " initial values for `" +
                                     x.field + "`, expected " + std::to_string(sizes.at(x.field)));
          }
          initial[x.field] = Eigen::Map<const Eigen::VectorXd>(f.values.data(), f.values.size());
          found = true;
        }
        if (!found) {
          throw CommunicationError("participant `" + name + "` gave no initial values for `" +
                                   x.field + "`.");
        }
      }
    }

    std::unique_ptr<Acceleration> acc;
    if (spec.acceleration) {
      acc = make_acceleration(*spec.acceleration);
      summary.acceleration = acc->name();
    }
    RunRecorder::Options ro;
    ro.run_dir = run_dir;
    for (const auto& m : spec.convergence) ro.residual_fields.push_back(m.field);
    if (ro.residual_fields.empty()) {
      for (const auto& x : spec.exchanges) ro.residual_fields.push_back(x.field);
    }
    ro.progress_fd = progress_fd;
    ro.windows = spec.windows;
    ro.output_interval = spec.output_interval;
    ro.case_hash = coupling_hash(spec);
    ro.case_name = spec.name;
    ro.state_hash = state_hash(spec);
    ro.coupling_toml = spec.root.table("coupling").to_toml();
    ro.participants_toml = spec.root.table("participants").to_toml();
    ro.window_size = spec.window_size;
    if (restart) ro.resume_window = restart->scheme.window;
    // interface.h5's /mesh: one entry per declared mesh name while the points match (the tube);
    // with a mapping, one per participant (each field lives on its writer's points).
    std::map<std::string, std::pair<int, std::vector<double>>> mesh_by_name;
    const bool matching = meshes.at(spec.first).same_points(meshes.at(spec.second));
    for (const auto& [name, p] : spec.participants)
      mesh_by_name[matching ? p.mesh : name] = {meshes.at(name).dim, meshes.at(name).coords};
    auto history = restart ? std::make_unique<InterfaceHistory>(
                                 run_dir / "interface.h5", sizes,
                                 interface_rows_before(spec, restart->scheme.window,
                                                       first_window_of(run_dir)))
                           : std::make_unique<InterfaceHistory>(run_dir / "interface.h5",
                                                                mesh_by_name, sizes);
    RunRecorder recorder(ro, std::move(history));
    for (const auto& note : spec.notes) recorder.log(note);
    HubLink ha(hub, spec.first), hb(hub, spec.second);
    auto maps_of = [&](const std::string& who) {
      const auto it = plan.find(who);
      return it == plan.end() ? std::map<std::string, std::shared_ptr<const mapping::Mapping>>{}
                              : it->second;
    };
    MappedLink la(ha, maps_of(spec.first)), lb(hb, maps_of(spec.second));
    CouplingScheme scheme(spec, {{spec.first, &la}, {spec.second, &lb}}, sizes, std::move(acc),
                          recorder);
    if (restart) {
      scheme.restore(restart->scheme);
      std::ostringstream os;
      os << "restart: continuing from " << restart_file.string() << " (start of window "
         << restart->scheme.window << ", t = " << restart->scheme.window * spec.window_size
         << " s); coupling.csv, iterations.csv and interface.h5 keep the windows before it (the "
         << "rest is dropped once window " << restart->scheme.window << " is accepted)";
      recorder.log(os.str());
    }
    if (branch) {
      for (const auto& line : describe_branch(*branch, spec)) recorder.log(line);
      scheme.restore(branch_state(*branch, spec, scheme.state()));
    }
    const auto loop_start = std::chrono::steady_clock::now();
    const double wait_before = hub.stats().wait_seconds;
    summary.startup_seconds = std::chrono::duration<double>(loop_start - t0).count();
    auto loop_done = [&] {
      summary.totals = scheme.totals();
      summary.mapping_seconds = la.apply_seconds() + lb.apply_seconds();
      summary.loop_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
      summary.loop_wait_seconds = hub.stats().wait_seconds - wait_before;
    };
    try {
      scheme.run(initial);
    } catch (...) {
      loop_done();
      throw;
    }
    loop_done();
    if (progress_fd >= 0) {
      [[maybe_unused]] auto n = ::write(progress_fd, "finishing\n", 10);
    }
    scheme.finish();
    hub.finish();
    summary.status = "completed";
  } catch (const std::exception& e) {
    hub.abort(e.what());
    summary.hub = hub.stats();
    summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    throw;
  }
  summary.hub = hub.stats();
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // SIGTERM/SIGINT (the launcher stopping the run) interrupt the blocking poll; the error path
  // then writes summary.json like any other ending. A vanished launcher must not kill us on
  // the next progress line: SIGPIPE is ignored and the write's EPIPE too.
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  if (print_version_if_asked(argc, argv, "partita-coupler")) return 0;
  constexpr const char* usage =
      "usage: partita-coupler <case.toml> <run folder> [--restart|--from <checkpoint.h5>]";
  if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::cout << usage << "\n"
                 "The coupler of a partitioned run; `fsi run CASE` starts it with the participants\n"
                 "(`fsi --help`). It writes the run folder's summary.json and interface history.\n";
    return 0;
  }
  const std::string mode = argc == 5 ? argv[3] : "";
  const bool start_args = mode == "--restart" || mode == "--from";
  if (argc != 3 && !start_args) {
    std::cerr << usage << "  (normally started by `fsi run`)\n";
    return exit_status::kBadInput;
  }
  const std::filesystem::path run_dir = argv[2];
  // One coupler per run folder: it holds an exclusive lock on the folder while it runs (released
  // by the kernel however it ends), so `fsi run --restart` can refuse a run that is still going
  // instead of writing over it. Checked before anything, summary.json included, is written.
  const int lock_fd = ::open(run_dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd >= 0 && ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    std::cerr << "partita-coupler: error: another coupler is running in " << run_dir.string()
              << "; one run folder takes one run at a time.\n";
    return exit_status::kBadInput;
  }
  Summary summary;
  int code = 0;
  try {
    const Start start = !start_args           ? Start::Fresh
                        : mode == "--restart" ? Start::Restart
                                              : Start::Branch;
    code = run(argv[1], run_dir, start, start_args ? argv[4] : "", summary);
  } catch (const CheckpointError& e) {  // an unusable checkpoint is the user's input
    summary.error = e.what();
    code = exit_status::kBadInput;
  } catch (const std::exception& e) {
    summary.error = e.what();
    code = exit_status::of(e);
  }
  if (g_signal != 0) {
    summary.status = "interrupted";
    summary.error = std::string("stopped by signal ") + strsignal(g_signal) +
                    (summary.error.empty() ? "" : " (" + summary.error + ")");
    code = exit_status::kSignalBase + g_signal;
  }
  if (code != 0) std::cerr << "partita-coupler: error: " << summary.error << std::endl;
  summary.write(run_dir / "summary.json");
  return code;
}
