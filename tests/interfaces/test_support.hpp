#pragma once
// Helpers for the transport tests: a private temp folder for ipc sockets, a thread-safe log sink
// for the hub, and a raw DEALER client that speaks bytes, not the participant API.
#include <sys/stat.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "partita/interfaces/wire.hpp"

namespace partita::test {

// A 0700 folder under /tmp (short: ipc paths are limited to 107 bytes), removed at the end.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = "/tmp/partita-ifc-XXXXXX";
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string ipc(const std::string& name = "coupler.sock") const {
    return "ipc://" + path_ + "/" + name;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

class LogSink {
 public:
  std::function<void(const std::string&)> fn() {
    return [this](const std::string& s) {
      std::lock_guard<std::mutex> lock(m_);
      lines_.push_back(s);
    };
  }
  std::vector<std::string> lines() const {
    std::lock_guard<std::mutex> lock(m_);
    return lines_;
  }
  std::size_t count_containing(const std::string& s) const {
    std::size_t n = 0;
    for (const auto& l : lines())
      if (l.find(s) != std::string::npos) ++n;
    return n;
  }

 private:
  mutable std::mutex m_;
  std::vector<std::string> lines_;
};

class RawDealer {
 public:
  explicit RawDealer(const std::string& endpoint) : sock_(ctx_, zmq::socket_type::dealer) {
    sock_.set(zmq::sockopt::linger, 0);
    sock_.connect(endpoint);
  }
  void send_bytes(const std::vector<std::byte>& b, bool more = false) {
    sock_.send(zmq::buffer(b.data(), b.size()),
               more ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }
  void send(const wire::Message& m) { send_bytes(wire::encode(m)); }
  // The next message, or nothing within `timeout`.
  std::optional<wire::Message> receive(std::chrono::milliseconds timeout) {
    zmq_pollitem_t item{sock_.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, timeout) <= 0) return std::nullopt;
    zmq::message_t msg;
    (void)sock_.recv(msg);
    return wire::decode(
        std::span<const std::byte>(static_cast<const std::byte*>(msg.data()), msg.size()));
  }
  // The Error the hub answered with (fails the test with a clear note otherwise).
  wire::ErrorMsg expect_error(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    auto m = receive(timeout);
    if (!m) throw std::runtime_error("no reply from the hub within the timeout");
    if (!std::holds_alternative<wire::ErrorMsg>(*m))
      throw std::runtime_error(std::string("expected Error, got ") +
                               wire::type_name(wire::type_of(*m)));
    return std::get<wire::ErrorMsg>(*m);
  }
  zmq::socket_t& socket() { return sock_; }

 private:
  zmq::context_t ctx_{1};
  zmq::socket_t sock_;
};

}  // namespace partita::test
