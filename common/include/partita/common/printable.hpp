#pragma once
// Text from outside (a peer's claimed name, an Error text from a participant, a value read from
// a case file, a log line of another process) made safe to print on a terminal or write into a
// log: control characters become visible escapes, so no such text can move the cursor, change
// colours, set a window title, clear the screen or fake a line of its own.
//
//   \n \r \t as written here;   other C0 codes, DEL: \xHH;
//   C1 codes (U+0080..U+009F, as UTF-8) and bytes that are not valid UTF-8: \xHH each byte.
// Printable ASCII (a backslash too) and valid UTF-8 of other code points pass unchanged, so
// escaping twice (the hub, then fsi) changes nothing more: printable(printable(s)) ==
// printable(s). A literal `\x1b` typed by a peer reads like an escaped ESC; no byte of it acts.
#include <string>
#include <string_view>

namespace partita {

enum class Quote { none, backticks };

std::string printable(std::string_view text, Quote quote = Quote::none);

// A message of several lines (a participant's error as the coupler recorded it): each line
// escaped as above, the newlines kept, every line after the first indented by `indent`, so no
// line of it can pass for a line of the program printing it.
std::string printable_lines(std::string_view text, std::string_view indent = "    ");

}  // namespace partita
