#include "partita/common/printable.hpp"

namespace partita {

namespace {
void hex(std::string& out, unsigned char c) {
  static constexpr char kDigits[] = "0123456789abcdef";
  out += "\\x";
  out += kDigits[c >> 4];
  out += kDigits[c & 15];
}

// Length of the valid UTF-8 sequence at s[i] (2 to 4), or 0. Overlong forms, surrogates and
// code points beyond U+10FFFF are not valid.
std::size_t utf8_length(std::string_view s, std::size_t i, unsigned& code) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  std::size_t n = 0;
  if (c >= 0xc2 && c <= 0xdf) {
    n = 2, code = c & 0x1fu;
  } else if (c >= 0xe0 && c <= 0xef) {
    n = 3, code = c & 0x0fu;
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4, code = c & 0x07u;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(k) & 0xc0) != 0x80) return 0;
    code = (code << 6) | (b(k) & 0x3fu);
  }
  const unsigned min = n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
  if (code < min || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return 0;
  return n;
}
}  // namespace

std::string printable(std::string_view text, Quote quote) {
  std::string out;
  out.reserve(text.size() + 2);
  if (quote == Quote::backticks) out += '`';
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
      ++i;
      continue;
    }
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c >= 0x80) {
      unsigned code = 0;
      const std::size_t n = utf8_length(text, i, code);
      if (n && !(code >= 0x80 && code <= 0x9f)) {  // C1 controls are escaped as well
        out.append(text.substr(i, n));
        i += n;
        continue;
      }
      for (std::size_t k = 0; k < (n ? n : 1); ++k) hex(out, static_cast<unsigned char>(text[i + k]));
      i += n ? n : 1;
      continue;
    } else {
      hex(out, c);
    }
    ++i;
  }
  if (quote == Quote::backticks) out += '`';
  return out;
}

std::string printable_lines(std::string_view text, std::string_view indent) {
  std::string out;
  std::size_t start = 0;
  while (true) {
    const std::size_t nl = text.find('\n', start);
    if (start > 0) {
      out += '\n';
      out += indent;
    }
    out += printable(text.substr(start, nl == std::string_view::npos ? nl : nl - start));
    if (nl == std::string_view::npos) break;
    start = nl + 1;
  }
  return out;
}

}  // namespace partita
