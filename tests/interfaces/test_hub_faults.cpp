// A hostile or confused peer: a raw DEALER sends garbage, truncated and multi-frame messages,
// wrong versions, tokens, types and size claims. The hub answers each with an Error that says
// what was wrong, logs it, never crashes, and a well-behaved participant still completes. Plus the
// timeouts on both ends, which must name who was waited for and for how long.
#include <gtest/gtest.h>

#include <exception>
#include <thread>

#include "coupler/transport/hub.hpp"
#include "partita/interfaces/framing.hpp"
#include "partita/interfaces/participant.hpp"
#include "test_support.hpp"

namespace w = partita::wire;
using namespace std::chrono_literals;
using partita::Participant;
using partita::coupler::Hub;
using partita::test::LogSink;
using partita::test::RawDealer;
using partita::test::TempDir;

namespace {

const std::vector<double> kTube = {0.0, 1.0, 2.0, 3.0};

Hub::Options options(const TempDir& dir, LogSink& log, double response_timeout = 5) {
  Hub::Options o;
  o.endpoint = dir.ipc();
  o.token = "secret-token";
  o.join_timeout_seconds = 10;
  o.response_timeout_seconds = response_timeout;
  o.log = log.fn();
  return o;
}

void put_u16(std::vector<std::byte>& f, std::size_t at, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) f[at + i] = static_cast<std::byte>((v >> (8 * i)) & 0xff);
}
void put_u64(std::vector<std::byte>& f, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) f[at + i] = static_cast<std::byte>((v >> (8 * i)) & 0xff);
}

std::string contains(const w::ErrorMsg& e, w::ErrorCode code, const std::string& text) {
  std::string problems;
  if (e.code != code)
    problems += std::string("code ") + w::error_code_name(e.code) + " instead of " +
                w::error_code_name(code) + "; ";
  if (e.text.find(text) == std::string::npos)
    problems += "text `" + e.text + "` lacks `" + text + "`";
  return problems;
}

// One explicit window for participant "solid", so the garbage can arrive at every stage.
void run_one_window(Hub& hub) {
  hub.join();
  hub.welcome("solid",
              w::Welcome{0.1, 0.1, 1, 0, {{"force", "tube", 1}}, {{"displacement", "tube", 1}}});
  hub.collect_initial("solid");
  hub.post("solid", w::Step{w::kOngoing, 0, 0, 0, {{"force", 1, {1, 2, 3, 4}}}});
  hub.collect("solid");
  hub.post("solid", w::Step{w::kWindowComplete, 1, 0, 0.1, {}});
  hub.finish();
}

}  // namespace

TEST(HubFaults, GarbageGetsAClearErrorAndTheRunStillCompletes) {
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"solid"});
  std::exception_ptr hub_error;
  std::thread coupler([&] {
    try {
      run_one_window(hub);
    } catch (...) {
      hub_error = std::current_exception();
    }
  });

  RawDealer raw(hub.endpoint());
  auto check = [&](const std::string& what, w::ErrorCode code, const std::string& text) {
    const auto e = raw.expect_error();
    EXPECT_EQ(contains(e, code, text), "") << what;
  };
  const auto hello = w::encode(w::Hello{"solid", "secret-token", {{"tube", 1, kTube}}});

  raw.send_bytes({std::byte{'h'}, std::byte{'i'}, std::byte{'!'}, std::byte{'!'}, std::byte{0}});
  check("garbage", w::ErrorCode::BadMagic, "not a Partita message");

  raw.send_bytes({});
  check("empty frame", w::ErrorCode::Truncated,
        "frame of 0 bytes is shorter than the 16-byte header");

  raw.send_bytes(std::vector<std::byte>(hello.begin(), hello.begin() + 30));
  check("truncated Hello", w::ErrorCode::Truncated, "Hello message: header claims a body of");

  raw.send_bytes(hello, /*more=*/true);
  raw.send_bytes(hello);
  check("two frames", w::ErrorCode::Malformed, "expected one frame per message, got 2");

  auto v1 = hello;
  put_u16(v1, 4, 1);  // a participant built against protocol 1
  raw.send_bytes(v1);
  check("version 1", w::ErrorCode::VersionMismatch,
        "peer speaks Partita wire version 1, this side speaks version 3");

  raw.send(w::Hello{"solid", "guessed", {{"tube", 1, kTube}}});
  check("wrong token", w::ErrorCode::BadToken, "token refused");

  raw.send(w::Hello{"sollid", "wrong-too", {}});
  const auto stranger = raw.expect_error();
  EXPECT_EQ(stranger.code, w::ErrorCode::BadToken);
  EXPECT_EQ(stranger.text.find("solid"), std::string::npos)
      << "a peer without the token must not learn the participant names: " << stranger.text;

  auto unknown = hello;
  put_u16(unknown, 6, 42);
  raw.send_bytes(unknown);
  check("unknown type", w::ErrorCode::UnknownType, "unknown message type 42");

  auto huge = hello;
  put_u64(huge, 8, std::uint64_t{1} << 50);
  raw.send_bytes(huge);
  check("oversized claim", w::ErrorCode::Oversized, "more than the message size limit");

  auto trailing = hello;
  trailing.push_back(std::byte{7});
  put_u64(trailing, 8, trailing.size() - w::kHeaderBytes);
  raw.send_bytes(trailing);
  check("trailing bytes", w::ErrorCode::Malformed, "1 trailing bytes after the last element");

  raw.send(w::Advance{0.1, 0, {}});
  check("Advance before Hello", w::ErrorCode::Unexpected,
        "got Advance from a peer that has not joined; send Hello first");

  raw.send(w::Hello{"sollid", "secret-token", {}});
  check("unknown name", w::ErrorCode::Unexpected,
        "unknown participant `sollid`; this run expects `solid` (did you mean `solid`?)");

  raw.send(w::ErrorMsg{w::ErrorCode::ParticipantFailed, "confused"});
  EXPECT_FALSE(raw.receive(200ms).has_value()) << "an Error must never be answered";

  // A REQ socket gets its answer inside a REQ envelope so it can read it.
  {
    zmq::context_t ctx;
    zmq::socket_t req(ctx, zmq::socket_type::req);
    req.set(zmq::sockopt::linger, 0);
    req.connect(hub.endpoint());
    req.send(zmq::buffer(hello.data(), hello.size()));
    zmq_pollitem_t item{req.handle(), 0, ZMQ_POLLIN, 0};
    ASSERT_EQ(zmq::poll(&item, 1, 5000ms), 1);
    zmq::message_t reply;
    (void)req.recv(reply);
    const auto m = w::decode(
        std::span<const std::byte>(static_cast<const std::byte*>(reply.data()), reply.size()));
    EXPECT_EQ(contains(std::get<w::ErrorMsg>(m), w::ErrorCode::Malformed,
                       "REQ sockets are not supported: connect with a DEALER socket"),
              "");
  }

  // Now the real participant joins and runs; the raw peer keeps interfering meanwhile.
  std::exception_ptr solid_error;
  std::thread solid([&] {
    try {
      Participant::Options o{"solid", hub.endpoint(), "secret-token", 5};
      Participant p(o);
      p.add_mesh("tube", 1, kTube);
      p.write("displacement", std::vector<double>(4, 0.0));
      p.initialize();
      while (p.ongoing()) {
        std::this_thread::sleep_for(100ms);  // leave the raw peer time to interfere
        p.write("displacement",
                std::vector<double>(p.read("force").begin(), p.read("force").end()));
        p.advance(p.window_size());
      }
      p.finalize();
    } catch (...) {
      solid_error = std::current_exception();
    }
  });
  // Wait until "solid" has joined, then try to take its name.
  for (int i = 0; i < 100 && log.count_containing("participant `solid` joined") == 0; ++i)
    std::this_thread::sleep_for(20ms);
  raw.send_bytes(hello);
  check("duplicate name", w::ErrorCode::Unexpected,
        "participant `solid` has already joined from another connection");

  solid.join();
  coupler.join();
  if (solid_error) std::rethrow_exception(solid_error);
  if (hub_error) std::rethrow_exception(hub_error);
  EXPECT_GE(log.count_containing("refused"), 14u);
  EXPECT_EQ(log.count_containing("secret-token"), 0u) << "the token must never be logged";
}

TEST(HubFaults, JoinedParticipantSendingTheWrongMessageIsToldWhatWasExpected) {
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"solid"});
  std::string hub_error;
  std::thread coupler([&] {
    try {
      hub.join();
      hub.welcome("solid", w::Welcome{0.1, 0.1, 1, 0, {}, {}});
      hub.collect_initial("solid");
    } catch (const std::exception& e) {
      hub_error = e.what();
    }
  });
  RawDealer raw(hub.endpoint());
  raw.send(w::Hello{"solid", "secret-token", {{"tube", 1, kTube}}});
  ASSERT_TRUE(std::holds_alternative<w::Welcome>(*raw.receive(5s)));
  raw.send(w::Advance{0.1, 0, {}});
  EXPECT_EQ(contains(raw.expect_error(), w::ErrorCode::Unexpected,
                     "got Advance, expected Initial (last told: Welcome)"),
            "");
  raw.send(w::Initial{{{"ghost", 1, {1.0}}}});
  EXPECT_EQ(contains(raw.expect_error(), w::ErrorCode::FieldMismatch,
                     "Initial from participant `solid`: field `ghost` is not one it writes "
                     "(writes: none)"),
            "");
  coupler.join();
  EXPECT_EQ(hub_error,
            "coupler: Initial from participant `solid`: field `ghost` is not one it writes "
            "(writes: none)");
}

TEST(HubFaults, SilentParticipantTimesOutNamingItAndTheWait) {
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log, /*response_timeout=*/0.5), {"solid"});
  std::string error;
  double elapsed = 0;
  std::thread coupler([&] {
    try {
      hub.join();
      hub.welcome("solid", w::Welcome{0.1, 1, 10, 0, {}, {}});
      hub.collect_initial("solid");
      hub.post("solid", w::Step{w::kOngoing, 3, 1, 0.3, {}});
      const auto t0 = std::chrono::steady_clock::now();
      try {
        hub.collect("solid");
      } catch (const partita::CommunicationError& e) {
        error = e.what();
      }
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      hub.abort(error);
    } catch (const std::exception& e) {
      error = std::string("unexpected: ") + e.what();
    }
  });
  RawDealer raw(hub.endpoint());
  raw.send(w::Hello{"solid", "secret-token", {}});
  ASSERT_TRUE(raw.receive(5s).has_value());
  raw.send(w::Initial{});
  ASSERT_TRUE(std::holds_alternative<w::Step>(*raw.receive(5s)));
  // ...and never answers the Step.
  coupler.join();
  EXPECT_EQ(error,
            "coupler: participant `solid` sent no Advance within 0.5 s (last told: Step for window "
            "3, iteration 1)");
  EXPECT_GE(elapsed, 0.45);
  EXPECT_LT(elapsed, 1.5);
}

TEST(HubFaults, JoinTimeoutNamesWhoIsMissingAndWhyOthersWereRefused) {
  TempDir dir;
  LogSink log;
  auto o = options(dir, log);
  o.join_timeout_seconds = 0.4;
  Hub hub(o, {"fluid", "solid"});
  RawDealer raw(hub.endpoint());
  raw.send(w::Hello{"fluid", "secret-token", {}});
  RawDealer stale(hub.endpoint());
  stale.send(w::Hello{"solid", "stale-token", {}});  // e.g. a participant left from an old run
  try {
    hub.join();
    FAIL();
  } catch (const partita::CommunicationError& e) {
    const std::string text = e.what();
    EXPECT_NE(text.find("timed out after 0.4 s waiting for participants to join: missing "
                        "`solid`; joined: `fluid`"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("1 Hello(s) refused"), std::string::npos) << text;
  }
  hub.abort("join timed out");
}

TEST(HubFaults, ParticipantTimeoutSaysHowLongAndForWhat) {
  TempDir dir;
  Participant::Options o{"fluid", dir.ipc("nobody.sock"), "t", 0.3};
  Participant p(o);
  p.add_mesh("tube", 1, kTube);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    p.initialize();
    FAIL();
  } catch (const partita::CommunicationError& e) {
    EXPECT_EQ(std::string(e.what()),
              "participant `fluid`: no reply from the coupler at " + dir.ipc("nobody.sock") +
                  " within 0.3 s while waiting for Welcome (the reply to Hello); is the coupler "
                  "running? (PARTITA_TIMEOUT sets this limit)");
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(elapsed, 1.0);
  EXPECT_THROW(p.advance(0.1), partita::CommunicationError);  // stays failed, says why
}

TEST(HubFaults, BindProblemsAreActionable) {
  LogSink log;
  Hub::Options o;
  o.token = "t";
  o.log = log.fn();
  o.endpoint = "ipc:///tmp/" + std::string(120, 'x') + "/coupler.sock";
  try {
    Hub hub(o, {"fluid"});
    FAIL();
  } catch (const partita::CommunicationError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes; the OS allows at most 107: use a shorter run "
                                         "folder"),
              std::string::npos)
        << e.what();
  }
  o.endpoint = "ipc:///tmp/partita-no-such-folder-4711/coupler.sock";
  EXPECT_THROW(Hub(o, {"fluid"}), partita::CommunicationError);
  o.token = "";
  EXPECT_THROW(Hub(o, {"fluid"}), partita::ConfigError);
}

TEST(HubFaults, SocketFolderOpenToOthersIsWarnedAbout) {
  TempDir dir;
  ::chmod(dir.path().c_str(), 0755);
  LogSink log;
  Hub hub(options(dir, log), {"fluid"});
  EXPECT_EQ(log.count_containing("is accessible to other users (mode 755); the run folder should "
                                 "be 0700"),
            1u);
}

// A participant failing before its handshake (report_error() before initialize()) sends a Hello
// without meshes and its Error right after. When that Hello completes the join, the Error may
// not have arrived yet: join() must still stop with the participant's own reason, never let the
// caller go on to a generic complaint about its absent mesh. Repeated to catch the race.
TEST(HubFaults, ErrorBeforeTheHandshakeIsTheReasonEveryTime) {
  const char* kReason = "partita-solid: solid.toml: `material.E` = -1; expected a positive number";
  for (int round = 0; round < 100; ++round) {
    TempDir dir;
    LogSink log;
    Hub hub(options(dir, log), {"fluid", "solid"});
    RawDealer fluid(hub.endpoint());
    fluid.send(w::Hello{"fluid", "secret-token", {{"tube", 1, kTube}}});
    std::thread solid([&] {
      Participant::Options o;
      o.name = "solid";
      o.endpoint = hub.endpoint();
      o.token = "secret-token";
      Participant p(o);
      p.report_error(kReason);
    });
    std::string error;
    try {
      hub.join();
      error = "join() returned";
    } catch (const partita::CommunicationError& e) {
      error = e.what();
    }
    solid.join();
    ASSERT_NE(error.find(kReason), std::string::npos) << "round " << round << ": " << error;
    ASSERT_NE(error.find("participant `solid` failed"), std::string::npos) << error;
  }
}

// Text from peers reaches coupler.log and, through fsi's log tail, the user's terminal: a
// claimed name, an Error text, a mesh name with escape sequences (clear screen, window title,
// colour) and newlines (a fake line) arrive escaped, every control character visible.
TEST(HubFaults, PeerTextIsLoggedWithControlCharactersEscaped) {
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"fluid", "solid"});
  const std::string hostile = "\x1b[2J\x1b]0;owned\x07\x1b[31m\nfsi: completed 100 windows";
  std::exception_ptr hub_error;
  std::string failure;
  std::thread coupler([&] {
    try {
      hub.join();
    } catch (const partita::CommunicationError& e) {
      failure = e.what();
    } catch (...) {
      hub_error = std::current_exception();
    }
  });
  RawDealer raw(hub.endpoint());
  raw.send(w::Hello{hostile, "wrong-token", {}});
  raw.send(w::ErrorMsg{w::ErrorCode::Unexpected, hostile});
  RawDealer other(hub.endpoint());
  other.send(w::Hello{hostile, "secret-token", {}});  // right token, unknown name
  for (int i = 0; i < 100 && log.lines().size() < 3; ++i) std::this_thread::sleep_for(20ms);
  // A joined participant's error keeps its lines, each escaped.
  RawDealer fluid(hub.endpoint());
  fluid.send(w::Hello{"fluid", "secret-token", {{"tube", 1, kTube}}});
  for (int i = 0; i < 100 && log.count_containing("`fluid` joined") == 0; ++i)
    std::this_thread::sleep_for(20ms);
  fluid.send(w::ErrorMsg{w::ErrorCode::Unexpected, "bad case\x1b[8m\nhint: fix it"});
  coupler.join();
  if (hub_error) std::rethrow_exception(hub_error);
  const auto lines = log.lines();
  ASSERT_GE(lines.size(), 3u);
  std::size_t escaped = 0;
  for (const auto& l : lines) {
    for (unsigned char c : l) EXPECT_TRUE(c >= 0x20 && c != 0x7f) << int(c) << " in " << l;
    const std::string shown = "\\x1b[2J\\x1b]0;owned\\x07\\x1b[31m\\nfsi: completed";
    if (l.find(shown) != std::string::npos) ++escaped;
  }
  EXPECT_GE(escaped, 3u) << "claimed name (wrong token), unjoined Error, unknown name";
  EXPECT_NE(failure.find("participant `fluid` failed"), std::string::npos) << failure;
  EXPECT_NE(failure.find("bad case\\x1b[8m\n  hint: fix it"), std::string::npos) << failure;
  EXPECT_EQ(failure.find('\x1b'), std::string::npos) << failure;
}

// Messages longer than a frame (partita/interfaces/framing.hpp, 1 MiB): a participant whose
// mesh has 300000 points sends its Hello, Initial and Advance (2.4 MB each) in three frames
// each, and the hub gets every value. A stranger's Hello of 8 MiB with a wrong token is refused
// at its first frame, once, and its other frames are dropped unread. A frame over 1 MiB is not read:
// ZeroMQ drops the connection (the stranger's single 2 MiB frame gets no answer).
TEST(HubFaults, MessagesLongerThanAFrameArriveWholeAndAStrangersAreRefusedAtTheFirst) {
  constexpr std::size_t kPoints = 300000;
  std::vector<double> x(kPoints);
  for (std::size_t i = 0; i < kPoints; ++i) x[i] = static_cast<double>(i);
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"solid"});

  std::vector<double> received;
  std::exception_ptr hub_error;
  std::thread coupler([&] {
    try {
      const auto hellos = hub.join();
      received = hellos.at("solid").meshes.at(0).coords;
      hub.welcome("solid", w::Welcome{0.1, 0.1, 1, 0, {{"force", "tube", 1}},
                                      {{"displacement", "tube", 1}}});
      const w::Initial init = hub.collect_initial("solid");
      EXPECT_EQ(init.fields.at(0).values, std::vector<double>(kPoints, 0.5));
      hub.post("solid", w::Step{w::kOngoing, 0, 0, 0, {{"force", 1, x}}});
      const w::Advance adv = hub.collect("solid");
      EXPECT_EQ(adv.fields.at(0).values, x) << "Advance of 2.4 MB reassembled";
      hub.post("solid", w::Step{w::kWindowComplete, 1, 0, 0.1, {}});
      hub.finish();
    } catch (...) {
      hub_error = std::current_exception();
    }
  });
  RawDealer stranger(hub.endpoint());
  const auto hello =
      w::encode(w::Hello{"solid", "guessed-token", {{"tube", 1, std::vector<double>(1 << 20, 1.0)}}});
  ASSERT_GT(hello.size(), 8 * w::kFrameBytes);
  for (std::size_t at = 0; at < hello.size(); at += w::kFrameBytes) {
    const std::size_t n = std::min(w::kFrameBytes, hello.size() - at);
    stranger.send_bytes(std::vector<std::byte>(hello.begin() + at, hello.begin() + at + n));
  }
  EXPECT_EQ(contains(stranger.expect_error(), w::ErrorCode::BadToken, "token refused"), "");
  EXPECT_FALSE(stranger.receive(300ms)) << "one refusal for the whole message";
  RawDealer oversized(hub.endpoint());
  oversized.send_bytes(std::vector<std::byte>(2 * w::kFrameBytes, std::byte{0}));
  EXPECT_FALSE(oversized.receive(300ms)) << "a frame over the limit is not read, so not answered";

  Participant::Options o;
  o.name = "solid";
  o.endpoint = hub.endpoint();
  o.token = "secret-token";
  Participant p(o);
  p.add_mesh("tube", 1, x);
  p.write("displacement", std::vector<double>(kPoints, 0.5));
  p.initialize();
  std::vector<double> force(kPoints);
  while (p.ongoing()) {
    p.read("force", force);
    p.write("displacement", force);
    p.advance(p.window_size());
  }
  p.finalize();
  coupler.join();
  if (hub_error) std::rethrow_exception(hub_error);
  EXPECT_EQ(received, x) << "Hello of 2.4 MB reassembled";
  EXPECT_EQ(force, x);
  EXPECT_EQ(log.count_containing("BadToken"), 1u);
}
