#pragma once
// The scheme's view of one participant: answer its pending request with a Step, then wait for
// its next Advance. The Hub implements it over ZeroMQ; tests implement it in-process with a
// function, so schemes are tested without processes.
#include <functional>
#include <string>

#include "coupler/transport/hub.hpp"
#include "partita/interfaces/wire.hpp"

namespace partita::coupler {

class Link {
 public:
  virtual ~Link() = default;
  virtual void post(const wire::Step& step) = 0;
  virtual wire::Advance collect() = 0;
};

class HubLink final : public Link {
 public:
  HubLink(Hub& hub, std::string participant) : hub_(hub), name_(std::move(participant)) {}
  void post(const wire::Step& step) override { hub_.post(name_, step); }
  wire::Advance collect() override { return hub_.collect(name_); }

 private:
  Hub& hub_;
  std::string name_;
};

// In-process participant: `solve` maps the Step (flags, fields read) to the Advance.
class FunctionLink final : public Link {
 public:
  using Solve = std::function<wire::Advance(const wire::Step&)>;
  explicit FunctionLink(Solve solve) : solve_(std::move(solve)) {}
  void post(const wire::Step& step) override { pending_ = step; }
  wire::Advance collect() override { return solve_(pending_); }

 private:
  Solve solve_;
  wire::Step pending_;
};

}  // namespace partita::coupler
