// Round trip of one coupling exchange through Partita's transport, against raw ZeroMQ.
//
// Partita: the hub posts a Step carrying N doubles, the participant (a thread) copies the read
// field into its write field and answers with an Advance carrying N doubles; timed on the hub
// side from post() to collect() returning. Raw: a ROUTER sends a frame of the Step's encoded size,
// a DEALER thread answers with a frame of the Advance's encoded size; same ipc transport, same
// byte counts, no encoding, checks or copies. The ratio is the cost of the protocol layer.
//
// Usage: bench_transport_roundtrip [reps_small=2000] [reps_large=200]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "coupler/transport/hub.hpp"
#include "partita/interfaces/participant.hpp"

namespace w = partita::wire;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kWarmup = 20;  // round trips discarded before timing (connection set-up, caches)

struct Summary {
  double median_us, p90_us;
};

Summary summarize(std::vector<double> us) {
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) { return us[static_cast<std::size_t>(q * double(us.size() - 1))]; };
  return {at(0.5), at(0.9)};
}

std::vector<double> partita_roundtrips(const std::string& endpoint, std::size_t n, int reps) {
  partita::coupler::Hub::Options ho;
  ho.endpoint = endpoint;
  ho.token = "bench";
  partita::coupler::Hub hub(ho, {"solid"});
  const int total = kWarmup + reps;
  std::thread solid([&] {
    partita::Participant p({"solid", hub.endpoint(), "bench", 60});
    std::vector<double> coords(n);
    for (std::size_t i = 0; i < n; ++i) coords[i] = double(i);
    p.add_mesh("wall", 1, coords);
    p.write("displacement", coords);
    p.initialize();
    while (p.ongoing()) {
      p.write("displacement", p.read("force"));
      p.advance(p.window_size());
    }
    p.finalize();
  });
  hub.join();
  hub.welcome("solid", w::Welcome{1e-3,
                                  1e-3 * total,
                                  std::uint64_t(total),
                                  0,
                                  {{"force", "wall", 1}},
                                  {{"displacement", "wall", 1}}});
  hub.collect_initial("solid");
  std::vector<double> us;
  w::Step step{w::kOngoing, 0, 0, 0, {{"force", 1, std::vector<double>(n, 1.5)}}};
  for (int r = 0; r < total; ++r) {
    step.window = std::uint64_t(r);
    const auto t0 = Clock::now();
    hub.post("solid", step);
    const auto a = hub.collect("solid");
    const auto t1 = Clock::now();
    if (a.fields.at(0).values.size() != n) std::abort();
    if (r >= kWarmup) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  hub.post("solid", w::Step{w::kWindowComplete, std::uint64_t(total), 0, 0, {}});
  hub.finish();
  solid.join();
  return us;
}

std::vector<double> raw_roundtrips(const std::string& endpoint, std::size_t out_bytes,
                                   std::size_t back_bytes, int reps) {
  zmq::context_t ctx(1);
  zmq::socket_t router(ctx, zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  router.bind(endpoint);
  const int total = kWarmup + reps;
  std::thread dealer_thread([&] {
    zmq::socket_t dealer(ctx, zmq::socket_type::dealer);
    dealer.set(zmq::sockopt::linger, 1000);  // ms: the last reply must leave before close
    dealer.connect(endpoint);
    std::vector<char> back(back_bytes, 'b');
    dealer.send(zmq::str_buffer("ready"));
    for (int r = 0; r < total; ++r) {
      zmq::message_t m;
      (void)dealer.recv(m);
      dealer.send(zmq::buffer(back));
    }
  });
  zmq::message_t id, hello;
  (void)router.recv(id);
  (void)router.recv(hello);
  std::vector<char> out(out_bytes, 'a');
  std::vector<double> us;
  for (int r = 0; r < total; ++r) {
    const auto t0 = Clock::now();
    router.send(zmq::buffer(id.data(), id.size()), zmq::send_flags::sndmore);
    router.send(zmq::buffer(out));
    zmq::message_t rid, reply;
    (void)router.recv(rid);
    (void)router.recv(reply);
    const auto t1 = Clock::now();
    if (reply.size() != back_bytes) std::abort();
    if (r >= kWarmup) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  dealer_thread.join();
  return us;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps_small = argc > 1 ? std::atoi(argv[1]) : 2000;
  const int reps_large = argc > 2 ? std::atoi(argv[2]) : 200;
  char tmpl[] = "/tmp/partita-bench-XXXXXX";
  if (!::mkdtemp(tmpl)) return 1;
  const std::string dir = tmpl;

  std::printf("transport round trip over ipc (Step with N doubles out, Advance with N back)\n");
  std::printf("%9s %6s | %12s %12s | %12s %12s | %7s\n", "N", "reps", "partita med", "p90",
              "raw zmq med", "p90", "ratio");
  int run = 0;
  for (const auto& [n, reps] : {std::pair<std::size_t, int>{1000, reps_small},
                                std::pair<std::size_t, int>{100000, reps_large}}) {
    const std::vector<double> values(n, 1.0);
    const std::size_t step_bytes =
        w::encoded_size(w::Step{w::kOngoing, 0, 0, 0, {{"force", 1, values}}});
    const std::size_t advance_bytes =
        w::encoded_size(w::Advance{1e-3, 0, {{"displacement", 1, values}}});
    const auto p = summarize(
        partita_roundtrips("ipc://" + dir + "/p" + std::to_string(run) + ".sock", n, reps));
    const auto r = summarize(raw_roundtrips("ipc://" + dir + "/r" + std::to_string(run) + ".sock",
                                            step_bytes, advance_bytes, reps));
    std::printf("%9zu %6d | %10.1f us %9.1f us | %10.1f us %9.1f us | %6.2fx\n", n, reps,
                p.median_us, p.p90_us, r.median_us, r.p90_us, p.median_us / r.median_us);
    std::fflush(stdout);  // one line per size as it finishes, also when piped
    ++run;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return 0;
}
