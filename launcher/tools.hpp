#pragma once
// fsi's Python commands (sweep, chart, report): tools/<command>.py, run with a Python 3 that has
// numpy and matplotlib. Found from where this fsi lies, so an installed fsi works without the
// source tree:
//   the tools folder  $PARTITA_TOOLS_DIR, else <folder of fsi>/../share/partita/tools (installed),
//                     else, for the fsi of the build tree only (build/bin), the source tools/
//   the interpreter   $PARTITA_PYTHON, else FSI_PYTHON of the build (default /usr/bin/python3)
#include <filesystem>
#include <string>
#include <vector>

namespace partita::launcher {

// The tools folder by the order above, or the folders tried (in `tried`) when none holds
// `<tool>.py`.
std::filesystem::path find_tools_dir(const std::string& tool,
                                     std::vector<std::filesystem::path>& tried);

// Replaces this process with `<python> <tools>/<tool>.py argv[2:]`, with PARTITA_FSI set to this
// fsi (so the tools start the same fsi); returns 1 after saying why when it cannot.
int exec_tool(const std::string& tool, int argc, char** argv);

}  // namespace partita::launcher
