#include "support.hpp"

#include <cmath>
#include <sstream>

#include "partita/common/error.hpp"

namespace partita::coupler::detail {

std::vector<FieldBlock> resolve_blocks(const std::vector<FieldBlock>& blocks, Eigen::Index n,
                                       const std::string& method) {
  if (blocks.empty()) return {FieldBlock{"interface", 0, n}};
  std::vector<bool> covered(static_cast<std::size_t>(n), false);
  for (const auto& b : blocks) {
    if (b.offset < 0 || b.size < 0 || b.offset + b.size > n) {
      std::ostringstream os;
      os << method << " acceleration: field block `" << b.name << "` (offset " << b.offset
         << ", size " << b.size << ") does not fit the interface vector of size " << n
         << ". The blocks given to initialize() must describe the vector passed to accelerate().";
      throw Error(os.str());
    }
    for (Eigen::Index i = b.offset; i < b.offset + b.size; ++i) {
      if (covered[static_cast<std::size_t>(i)]) {
        throw Error(method + " acceleration: field block `" + b.name +
                    "` overlaps another block at entry " + std::to_string(i) + ".");
      }
      covered[static_cast<std::size_t>(i)] = true;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!covered[static_cast<std::size_t>(i)]) {
      throw Error(method + " acceleration: entry " + std::to_string(i) +
                  " of the interface vector belongs to no field block.");
    }
  }
  return blocks;
}

void require_size(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out, Eigen::Index expected,
                  const std::string& method) {
  if (x_in.size() != x_out.size() || (expected >= 0 && x_in.size() != expected)) {
    std::ostringstream os;
    os << method << " acceleration: x^k has " << x_in.size() << " entries and H(x^k) has "
       << x_out.size() << (expected >= 0 ? "; earlier calls had " + std::to_string(expected) : "")
       << ". The interface vector must keep its layout for the whole run.";
    throw Error(os.str());
  }
}

namespace {
void check_one(const Eigen::VectorXd& v, const char* what, const std::vector<FieldBlock>& blocks,
               const std::string& method, int window, int iteration) {
  for (const auto& b : blocks) {
    for (Eigen::Index i = b.offset; i < b.offset + b.size; ++i) {
      if (!std::isfinite(v[i])) {
        std::ostringstream os;
        // The accelerators count windows from 1; logs and coupling.csv from 0.
        os << method << " acceleration, window " << window - 1 << ", iteration " << iteration
           << ": "
           << what << " holds " << v[i] << " in field `" << b.name << "` at entry " << i - b.offset
           << ". A participant diverged or failed; look at its log for the first "
           << "non-finite value, and at the residual history of the previous iterations (a "
           << "growing residual points to an unstable coupling: lower the relaxation).";
        throw NumericalError(os.str());
      }
    }
  }
}
}  // namespace

void require_finite(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out,
                    const std::vector<FieldBlock>& blocks, const std::string& method, int window,
                    int iteration) {
  check_one(x_in, "the input x^k", blocks, method, window, iteration);
  check_one(x_out, "the output H(x^k)", blocks, method, window, iteration);
}

}  // namespace partita::coupler::detail

namespace partita::coupler::detail {

const std::vector<double>& saved_entry(const SavedState& state, const std::string& key,
                                       std::ptrdiff_t size, const std::string& method) {
  const auto it = state.find(key);
  if (it == state.end()) {
    throw Error(method + " acceleration state: entry `" + key +
                "` is missing (a checkpoint written by another acceleration kind or version)");
  }
  if (size >= 0 && it->second.size() != static_cast<std::size_t>(size)) {
    throw Error(method + " acceleration state: entry `" + key + "` has " +
                std::to_string(it->second.size()) + " values, expected " + std::to_string(size) +
                " (a checkpoint of another case or version)");
  }
  return it->second;
}

long long saved_integer(const SavedState& state, const std::string& key, long long lo,
                        long long hi, const std::string& method) {
  const double v = saved_entry(state, key, 1, method)[0];
  if (!(v >= static_cast<double>(lo) && v <= static_cast<double>(hi)) || v != std::floor(v)) {
    throw Error(method + " acceleration state: entry `" + key + "` = " + std::to_string(v) +
                " is not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "] (a damaged checkpoint)");
  }
  return static_cast<long long>(v);
}

}  // namespace partita::coupler::detail
