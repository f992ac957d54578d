#pragma once
// Reading a runner's command line (and its --scene file): as CLI11_PARSE, but a refusal quotes a
// long value in part. A 10 MB scene value or a 309-digit number would otherwise be echoed whole;
// the message keeps its start and says how long it was.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <string>

namespace granlayer::programs {

/// `message` with every run of more than `longest` characters without a space cut to its first
/// `kept` (all of it when `kept` is more), followed by how many characters the run had.
inline std::string with_long_words_cut(const std::string& message, std::size_t longest = 200,
                                       std::size_t kept = 60) {
  std::string out;
  std::size_t start = 0;
  while (start < message.size()) {
    const std::size_t space = message.find_first_of(" \n", start);
    const std::size_t end = space == std::string::npos ? message.size() : space;
    if (end - start > longest) {
      out.append(message, start, std::min(kept, end - start));
      out += "... (" + std::to_string(end - start) + " characters)";
    } else {
      out.append(message, start, end - start);
    }
    if (end < message.size()) out += message[end];
    start = end + 1;
  }
  return out;
}

/// Parses the command line into `app`. Returns -1 when the run goes on, else the exit code (0
/// after --help, CLI11's code after a refusal, whose message is on stderr).
inline int parse_command_line(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "%s\nRun with --help for more information.\n",
                 with_long_words_cut(e.what()).c_str());
    return e.get_exit_code();
  }
  return -1;
}

}  // namespace granlayer::programs
