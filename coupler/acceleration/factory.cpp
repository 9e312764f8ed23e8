// make_acceleration: the [coupling.acceleration] table of a case file.
//
// Defaults and why (see README.md for the longer version):
//   aitken   initial_relaxation 0.5, min_relaxation 1e-3, max_relaxation 2, reuse_last false
//   iqn-ils  initial_relaxation 0.5, max_columns 100, reused_windows 10, filter "qr2",
//            filter_limit 1e-2, scaling "value"
//   iqn-imvj initial_relaxation 0.5, max_columns 100, filter "qr2", filter_limit 1e-2,
//            scaling "value", restart "svd", chunk 8, svd_truncation 1e-4, svd_max_rank 100
//   constant relaxation has no default: a fixed factor is a property of the case.
#include <algorithm>
#include <map>

#include "acceleration.hpp"
#include "aitken.hpp"
#include "constant.hpp"
#include "iqn_ils.hpp"
#include "iqn_imvj.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/common/strings.hpp"

namespace partita::coupler {

namespace {
const std::vector<std::string> kKinds = {"none", "constant", "aitken", "iqn-ils", "iqn-imvj"};

const std::map<std::string, std::vector<std::string>>& keys_by_kind() {
  static const std::map<std::string, std::vector<std::string>> keys = {
      {"none", {"kind"}},
      {"constant", {"kind", "relaxation"}},
      {"aitken", {"kind", "initial_relaxation", "min_relaxation", "max_relaxation", "reuse_last"}},
      {"iqn-ils",
       {"kind", "initial_relaxation", "max_columns", "reused_windows", "filter", "filter_limit",
        "scaling"}},
      {"iqn-imvj",
       {"kind", "initial_relaxation", "max_columns", "filter", "filter_limit", "scaling", "restart",
        "chunk", "svd_truncation", "svd_max_rank"}},
  };
  return keys;
}

// Unknown keys are errors. A key that belongs to another kind gets that said; anything else goes
// to Config::check_keys, which suggests the nearest accepted name.
void check_kind_keys(const Config& table, const std::string& kind) {
  auto allowed = keys_by_kind().at(kind);
  // Sub-tables named after a kind hold that kind's options (see make_acceleration).
  for (const auto& k : kKinds) allowed.push_back(k);
  for (const auto& key : table.keys()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::vector<std::string> owners;
    for (const auto& [other, other_keys] : keys_by_kind()) {
      if (std::find(other_keys.begin(), other_keys.end(), key) != other_keys.end()) {
        owners.push_back(other);
      }
    }
    if (owners.empty()) continue;
    std::string of = "`" + owners[0] + "`";
    for (std::size_t i = 1; i < owners.size(); ++i) of += " and kind = `" + owners[i] + "`";
    table.fail(key, "is a key of kind = " + of + ", not of kind = `" + kind +
                        "`. Accepted keys for kind = `" + kind + "`: " + join_quoted(allowed) +
                        ".");
  }
  try {
    table.check_keys(allowed);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string(e.what()) + " (These are the keys of kind = `" + kind + "`.)");
  }
}

std::unique_ptr<Acceleration> build(const Config& table, const std::string& kind);

double initial_relaxation(const Config& table) {
  return table.number("initial_relaxation", 0.5, {.min = 0.0, .max = 1.0, .min_exclusive = true});
}

int max_columns(const Config& table, int fallback) {
  // The upper bound only keeps the value within int; it is far beyond any useful history.
  return static_cast<int>(table.integer("max_columns", fallback, {.min = 1, .max = 10000}));
}

QrFilter qr_filter(const Config& table) {
  const std::string filter = table.choice("filter", {"qr1", "qr2", "none"}, "qr2");
  return filter == "qr1" ? QrFilter::qr1 : filter == "qr2" ? QrFilter::qr2 : QrFilter::none;
}

double filter_limit(const Config& table, double fallback) {
  // |R_ii| <= |v_i| always, so a limit >= 1 would filter every column (pure relaxation).
  return table.number("filter_limit", fallback,
                      {.min = 0.0, .max = 1.0, .min_exclusive = true, .max_exclusive = true});
}

BlockScaling block_scaling(const Config& table) {
  const std::string scaling = table.choice("scaling", {"residual", "value", "none"}, "value");
  return scaling == "residual" ? BlockScaling::residual
         : scaling == "value"  ? BlockScaling::value
                               : BlockScaling::none;
}

std::unique_ptr<Acceleration> build_imvj(const Config& table) {
  IqnImvjOptions o;
  o.initial_relaxation = initial_relaxation(table);
  o.max_columns = max_columns(table, o.max_columns);
  o.filter = qr_filter(table);
  o.filter_limit = filter_limit(table, o.filter_limit);
  o.scaling = block_scaling(table);
  const std::string restart = table.choice("restart", {"none", "zero", "svd"}, "svd");
  o.restart = restart == "none"   ? ImvjRestart::none
              : restart == "zero" ? ImvjRestart::zero
                                  : ImvjRestart::svd;
  // A key that the chosen restart mode ignores is an error, not silently dropped.
  const auto only_for = [&](const char* key, const std::string& modes) {
    table.fail(key, "has no effect with restart = \"" + restart + "\"; it applies to restart = " +
                        modes + ". Remove it, or choose that restart mode.");
  };
  if (o.restart == ImvjRestart::none && table.has("chunk"))
    only_for("chunk", "\"zero\" or \"svd\"");
  if (o.restart != ImvjRestart::svd) {
    if (table.has("svd_truncation")) only_for("svd_truncation", "\"svd\"");
    if (table.has("svd_max_rank")) only_for("svd_max_rank", "\"svd\"");
  }
  o.chunk = static_cast<int>(table.integer("chunk", o.chunk, {.min = 1, .max = 10000}));
  o.svd_truncation =
      table.number("svd_truncation", o.svd_truncation,
                   {.min = 0.0, .max = 1.0, .min_exclusive = true, .max_exclusive = true});
  o.svd_max_rank =
      static_cast<int>(table.integer("svd_max_rank", o.svd_max_rank, {.min = 1, .max = 10000}));
  return std::make_unique<IqnImvj>(o);
}
}  // namespace

std::unique_ptr<Acceleration> make_acceleration(const Config& top) {
  // Options sit either beside `kind`, or in a sub-table named after the kind:
  //   [coupling.acceleration]          kind = "iqn-ils"
  //   [coupling.acceleration.iqn-ils]  initial_relaxation = 0.01 ...
  //   [coupling.acceleration.aitken]   initial_relaxation = 0.01
  // so one case file holds the settings of several kinds and switching is one line
  // (`--set coupling.acceleration.kind=aitken`, or a sweep over kinds).
  const std::string kind = top.choice("kind", kKinds);
  for (const auto& k : kKinds) {
    if (top.has(k)) top.table(k);  // each such key must be a table
  }
  const bool nested = top.has(kind);
  if (nested) {
    for (const auto& key : top.keys()) {
      if (key != "kind" && std::find(kKinds.begin(), kKinds.end(), key) == kKinds.end()) {
        top.fail(key, "options of kind = `" + kind + "` are in `[" + top.key_path(kind) +
                          "]`; put this key there, or remove that table.");
      }
    }
  }
  // The other kinds' tables are checked too, so a typo there is found now, not on the day the
  // kind is switched.
  for (const auto& other : kKinds) {
    if (other != kind && top.has(other)) build(top.table(other), other);
  }
  return build(nested ? top.table(kind) : top, kind);
}

namespace {
std::unique_ptr<Acceleration> build(const Config& table, const std::string& kind) {
  check_kind_keys(table, kind);

  if (kind == "none") return std::make_unique<ConstantRelaxation>(1.0, "none");

  if (kind == "constant") {
    const double omega = table.number(
        "relaxation", {.min = 0.0, .max = 2.0, .min_exclusive = true, .max_exclusive = true});
    return std::make_unique<ConstantRelaxation>(omega, "constant");
  }

  if (kind == "aitken") {
    const Range positive{.min = 0.0, .max = std::nullopt, .min_exclusive = true};
    AitkenOptions o;
    o.initial_relaxation = initial_relaxation(table);
    o.min_relaxation = table.number("min_relaxation", o.min_relaxation, positive);
    o.max_relaxation = table.number("max_relaxation", o.max_relaxation, positive);
    if (o.max_relaxation < o.min_relaxation) {
      table.fail(table.has("max_relaxation") ? "max_relaxation" : "min_relaxation",
                 "the safeguard needs min_relaxation <= max_relaxation; found " +
                     std::to_string(o.min_relaxation) + " > " + std::to_string(o.max_relaxation) +
                     ".");
    }
    o.reuse_last = table.boolean("reuse_last", o.reuse_last);
    return std::make_unique<AitkenRelaxation>(o);
  }

  if (kind == "iqn-imvj") return build_imvj(table);

  IqnIlsOptions o;
  o.initial_relaxation = initial_relaxation(table);
  o.max_columns = max_columns(table, o.max_columns);
  // The upper bound only keeps the value within int.
  o.reused_windows =
      static_cast<int>(table.integer("reused_windows", o.reused_windows, {.min = 0, .max = 10000}));
  o.filter = qr_filter(table);
  o.filter_limit = filter_limit(table, o.filter_limit);
  o.scaling = block_scaling(table);
  return std::make_unique<IqnIls>(o);
}
}  // namespace

}  // namespace partita::coupler
