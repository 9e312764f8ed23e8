#include "partita/common/settings_check.hpp"

#include <cstdlib>
#include <iostream>
#include <string>

#include "partita/common/error.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/common/printable.hpp"

namespace partita {

std::optional<int> check_settings_if_asked(int argc, char** argv, std::string_view program,
                                           const std::function<void(const Config&)>& read) {
  if (argc < 2 || std::string_view(argv[1]) != "--check") return std::nullopt;
  if (argc != 3) {
    std::cerr << program << ": usage: " << program << " --check SETTINGS.toml\n";
    return exit_status::kBadInput;
  }
  const std::filesystem::path file = argv[2];
  try {
    const char* base = std::getenv("PARTITA_CASE_DIR");
    read(Config::load(file, base && *base ? std::filesystem::path(base) : file.parent_path(),
                      "settings file"));
  } catch (const std::exception& e) {
    std::cerr << program << ": " << (dynamic_cast<const Error*>(&e) ? "" : "internal error: ")
              << e.what() << "\n";
    return exit_status::of(e);
  }
  std::cout << program << ": " << printable(file.string()) << ": settings valid\n";
  return exit_status::kSuccess;
}

}  // namespace partita
