#include "partita/common/names.hpp"

#include "partita/common/printable.hpp"

namespace partita {

namespace {
bool alnum(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
}
}  // namespace

namespace {
std::string problem(std::string_view name, bool dots) {
  if (name.empty()) return "is empty";
  if (name.size() > kMaxNameLength) {
    return "has " + std::to_string(name.size()) + " characters (at most " +
           std::to_string(kMaxNameLength) + ")";
  }
  if (!alnum(name[0])) return "starts with " + printable(name.substr(0, 1), Quote::backticks);
  for (char c : name) {
    if (!alnum(c) && c != '_' && c != '-' && !(dots && c == '.')) {
      return "contains " + printable(std::string_view(&c, 1), Quote::backticks);
    }
  }
  return "";
}

}  // namespace

std::string name_problem(std::string_view name) { return problem(name, false); }
std::string file_name_problem(std::string_view name) { return problem(name, true); }

std::string file_name_rule() {
  return "a file name here is 1 to " + std::to_string(kMaxNameLength) +
         " characters from A-Z a-z 0-9 _ - . and starts with a letter or a digit (no folders)";
}

std::string name_rule() {
  return "a name is 1 to " + std::to_string(kMaxNameLength) +
         " characters from A-Z a-z 0-9 _ - and starts with a letter or a digit (names become "
         "file names in the run folder)";
}

}  // namespace partita
