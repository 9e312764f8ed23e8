#pragma once
// Acceleration of the interface fixed-point iteration  x^{k+1} = accelerate(x^k, H(x^k)).
//
// x is the iterated interface vector (serial schemes: the second participant's output; parallel
// schemes: both outputs stacked). H is one pass through the participants. Its blocks (fields) are
// described by FieldBlock so that schemes which stack fields of different magnitude can scale.
//
// Call order per window:
//   start_window();                       // before iteration 0
//   repeat: x = accelerate(x, H(x));      // each non-converged iteration
//   end_window();                         // after the window converged (or was accepted)
#include <Eigen/Dense>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace partita {
class Config;
}

namespace partita::coupler {

// The memory an acceleration carries from window to window, as named arrays of doubles
// (integers stored exactly, |n| < 2^53), for restart checkpoints. Saved between windows (after
// end_window(), before start_window()); loading it into a fresh object of the same kind and
// options, initialized with the same blocks, continues bit for bit as the saved object would.
using SavedState = std::map<std::string, std::vector<double>>;

struct FieldBlock {
  std::string name;
  Eigen::Index offset = 0;
  Eigen::Index size = 0;
};

class Acceleration {
 public:
  virtual ~Acceleration() = default;
  virtual void initialize(const std::vector<FieldBlock>& blocks) { blocks_ = blocks; }
  virtual void start_window() {}
  // x_in = x^k (input of H), x_out = H(x^k). Returns x^{k+1}.
  virtual Eigen::VectorXd accelerate(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out) = 0;
  virtual void end_window() {}
  // For the per-window log: last relaxation factor used (NaN where not meaningful) and the
  // number of quasi-Newton columns in use (0 where not meaningful).
  virtual double relaxation() const = 0;
  virtual int columns() const { return 0; }
  virtual std::string name() const = 0;
  // Restart: the memory between windows, and its restoration. load() throws partita::Error
  // naming the entry that is missing or has the wrong size (a checkpoint of another kind,
  // case or version).
  virtual SavedState save() const = 0;
  virtual void load(const SavedState& state) = 0;

 protected:
  std::vector<FieldBlock> blocks_;
};

// Builds the acceleration described by a [coupling.acceleration] table:
//   kind = "none" | "constant" | "aitken" | "iqn-ils" | "iqn-imvj"
// constant:  relaxation (0, 2)
// aitken:    initial_relaxation (0, 1], min_relaxation, max_relaxation (safeguard), reuse_last
// iqn-ils:   initial_relaxation, max_columns, reused_windows, filter ("qr1" | "qr2" | "none"),
//            filter_limit, scaling ("residual" | "value" | "none")
// iqn-imvj:  initial_relaxation, max_columns, filter, filter_limit, scaling (as iqn-ils),
//            restart ("none" | "zero" | "svd"), chunk, svd_truncation, svd_max_rank
// Defaults, ranges and the reasons for them: README.md beside this file.
std::unique_ptr<Acceleration> make_acceleration(const Config& table);

}  // namespace partita::coupler
