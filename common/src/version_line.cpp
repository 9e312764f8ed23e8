#include <iostream>

#include "partita/common/version.hpp"

namespace partita {

std::string version_line(std::string_view program) {
  return std::string(program) + " " + std::string(version()) + " (revision " +
         std::string(revision()) + ")";
}

bool print_version_if_asked(int argc, char** argv, std::string_view program) {
  if (argc != 2 || std::string_view(argv[1]) != "--version") return false;
  std::cout << version_line(program) << std::endl;
  return true;
}

}  // namespace partita
