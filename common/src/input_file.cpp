#include "partita/common/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "partita/common/error.hpp"
#include "partita/common/printable.hpp"

namespace partita {

namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_input_file(const std::filesystem::path& file, const std::string& what) {
  const std::string name = printable(file.string());
  // O_NONBLOCK: opening a FIFO without a writer returns at once instead of waiting for one.
  Fd f{::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (f.fd < 0) {
    const int err = errno;
    if (err == ENOENT) throw ConfigError(name + ": no such " + what + ".");
    throw ConfigError(name + ": cannot open the " + what + ": " + std::strerror(err) + ".");
  }
  struct stat st{};
  if (::fstat(f.fd, &st) != 0) {
    throw ConfigError(name + ": cannot read the " + what + ": " + std::strerror(errno) + ".");
  }
  if (!S_ISREG(st.st_mode)) {
    throw ConfigError(name + " is " + kind_of(st.st_mode) + ", not a " + what +
                      ": give the path of a regular TOML file.");
  }
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > kMaxInputFileBytes) {
    throw ConfigError(name + ": the " + what + " has " + std::to_string(size) +
                      " bytes; at most " + std::to_string(kMaxInputFileBytes) +
                      " (1 MiB) are read. A case file holds settings, not data: put large "
                      "data (meshes, point sets) in files it names.");
  }
  // Regular files never block; the flag is dropped anyway so reads behave as usual.
  ::fcntl(f.fd, F_SETFL, ::fcntl(f.fd, F_GETFL) & ~O_NONBLOCK);
  std::string text;
  std::vector<char> buf(64 * 1024);
  while (true) {
    const ssize_t n = ::read(f.fd, buf.data(), buf.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw ConfigError(name + ": cannot read the " + what + ": " + std::strerror(errno) + ".");
    }
    if (n == 0) break;
    text.append(buf.data(), static_cast<std::size_t>(n));
    // A file that grows while it is read is held to the same limit.
    if (text.size() > kMaxInputFileBytes) {
      throw ConfigError(name + ": the " + what + " grew beyond " +
                        std::to_string(kMaxInputFileBytes) + " bytes while it was read.");
    }
  }
  return text;
}

namespace {

// A small lexer that knows just enough TOML to count nesting: strings (so brackets and dots in
// them do not count), comments, table headers, keys and bracketed values.
class DepthScan {
 public:
  explicit DepthScan(std::string_view t) : t_(t) {}

  int run() {
    while (i_ < t_.size()) statement();
    return max_;
  }
  // The offset of the first byte >= 0x80 outside strings and comments, or npos. TOML allows
  // non-ASCII text only there; toml++ 3.3 (Debian 12) reaches an unreachable branch
  // (undefined behaviour in a release build) classifying such a byte as whitespace.
  std::size_t non_ascii() const { return non_ascii_; }

 private:
  char peek(std::size_t k = 0) const { return i_ + k < t_.size() ? t_[i_ + k] : '\0'; }
  // Called at every byte the scan steps over outside strings and comments.
  void outside(std::size_t at) {
    if (non_ascii_ == std::string_view::npos && at < t_.size() &&
        static_cast<unsigned char>(t_[at]) >= 0x80)
      non_ascii_ = at;
  }
  void note(int depth) { max_ = std::max(max_, depth); }
  void skip_blanks() {
    while (peek() == ' ' || peek() == '\t') ++i_;
  }
  void skip_line() {
    while (i_ < t_.size() && t_[i_] != '\n') ++i_;
  }

  // A string starting at i_ (", ', """ or '''); leaves i_ after it.
  void string() {
    const char q = peek();
    const bool multi = peek(1) == q && peek(2) == q;
    i_ += multi ? 3 : 1;
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (c == '\\' && q == '"') {
        i_ += 2;
        continue;
      }
      if (c == '\n' && !multi) return;  // unterminated: the parser reports it
      if (c == q && (!multi || (peek(1) == q && peek(2) == q))) {
        i_ += multi ? 3 : 1;
        return;
      }
      ++i_;
    }
  }

  // Key parts up to (not including) `stop` ('=' or ']'): the number of parts.
  int key(char stop) {
    int parts = 1;
    while (i_ < t_.size() && peek() != stop && peek() != '\n') {
      if (peek() == '"' || peek() == '\'') {
        string();
        continue;
      }
      if (peek() == '.') ++parts;
      outside(i_);
      ++i_;
    }
    return parts;
  }

  void statement() {
    skip_blanks();
    const char c = peek();
    if (c == '\n' || c == '\r') {
      ++i_;
      return;
    }
    if (c == '#') return skip_line();
    if (c == '[') {
      const bool array = peek(1) == '[';
      i_ += array ? 2 : 1;
      header_ = key(']') + (array ? 1 : 0);
      note(header_);
      while (i_ < t_.size() && peek() != '\n' && peek() != '#') outside(i_++);
      return skip_line();  // after ']' only a comment may follow
    }
    const int k = key('=');
    note(header_ + k);
    if (peek() == '=') {
      ++i_;
      value(header_ + k);
    }
  }

  // A value after '=': brackets nest, and keys inside inline tables add their parts.
  void value(int base) {
    // Per open bracket: its kind and the depth inside it.
    std::vector<std::pair<char, int>> open;
    bool in_key = false;  // inside an inline table, before its '='
    int depth = base;
    int parts = 1;
    while (i_ < t_.size()) {
      const char c = peek();
      if (c == '\n' && open.empty()) return;
      if (c == '"' || c == '\'') {
        string();
        continue;
      }
      if (c == '#') {
        skip_line();
        continue;
      }
      if (c == '[' || c == '{') {
        open.emplace_back(c, depth);
        depth += 1;
        note(depth);
        in_key = c == '{';
        parts = 1;
      } else if (c == ']' || c == '}') {
        if (open.empty()) return;
        depth = open.back().second;
        open.pop_back();
        in_key = false;
      } else if (in_key && c == '.') {
        ++parts;
      } else if (in_key && c == '=') {
        depth += parts - 1;  // the inline table's dotted key (its first part is the '{')
        note(depth);
        in_key = false;
      } else if (c == ',' && !open.empty()) {
        depth = open.back().second + 1;
        in_key = open.back().first == '{';
        parts = 1;
      }
      outside(i_);
      ++i_;
    }
  }

  std::string_view t_;
  std::size_t i_ = 0;
  int header_ = 0;
  int max_ = 0;
  std::size_t non_ascii_ = std::string_view::npos;
};

}  // namespace

int toml_depth(std::string_view text) { return DepthScan(text).run(); }

void check_toml_depth(std::string_view text, const std::string& origin) {
  DepthScan scan(text);
  const int depth = scan.run();
  if (const std::size_t at = scan.non_ascii(); at != std::string_view::npos) {
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
    throw ConfigError(printable(origin) + ":" + std::to_string(line) +
                      ": a non-ASCII character outside a string or comment; TOML allows them "
                      "only in quoted strings and comments (keys and table names are ASCII "
                      "letters, digits, '_' and '-'): quote the key or remove the character.");
  }
  if (depth > kMaxTomlDepth) {
    throw ConfigError(printable(origin) + ": tables or arrays nested " + std::to_string(depth) +
                      " levels deep (dotted keys and table headers count one level per part); at "
                      "most " + std::to_string(kMaxTomlDepth) + " are read. No case needs more "
                      "than a few: check the file for a generated or corrupted header.");
  }
}

}  // namespace partita
