#pragma once
// Helpers shared by the acceleration methods (internal to coupler/acceleration).
#include <string>
#include <vector>

#include "acceleration.hpp"

namespace partita::coupler::detail {

// The blocks to use for a vector of size n: `blocks` when given, otherwise one block spanning
// the whole vector (a serial scheme that never called initialize()). Throws partita::Error when
// the blocks do not tile [0, n) exactly, because the scheme and the acceleration then disagree
// about the layout of the stacked vector.
std::vector<FieldBlock> resolve_blocks(const std::vector<FieldBlock>& blocks, Eigen::Index n,
                                       const std::string& method);

// Throws partita::Error when x_in and x_out differ in size, or differ from the size `expected`
// seen before (expected < 0: none yet).
void require_size(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out, Eigen::Index expected,
                  const std::string& method);

// Throws partita::NumericalError when x_in or x_out holds a NaN or infinity, naming the method,
// the window, the iteration, the block and the entry, so a diverging participant is found
// before its NaN spreads into the quasi-Newton history.
// state[key], which must exist and (size >= 0) have `size` entries; else partita::Error
// naming the method and the key.
const std::vector<double>& saved_entry(const SavedState& state, const std::string& key,
                                       std::ptrdiff_t size, const std::string& method);
// A saved integer: saved_entry(key, 1)[0], which must be a whole number in [lo, hi].
long long saved_integer(const SavedState& state, const std::string& key, long long lo,
                        long long hi, const std::string& method);

void require_finite(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out,
                    const std::vector<FieldBlock>& blocks, const std::string& method, int window,
                    int iteration);

}  // namespace partita::coupler::detail
