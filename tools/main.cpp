// animz: the command-line front end. Each command lives in tools/cmd_<name>.cpp as
//   int cmd_<name>(std::span<const std::string> args);   // args: the words after the command name
// and is registered by one line in ANIMZ_COMMANDS below (tools/CMakeLists.txt picks up cmd_*.cpp itself).
#include <algorithm>
#include <iostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cli.h"

// X(name, one-line summary). One line per command; the list declares the functions and fills the table, so a
// command cannot be listed without its declaration or the other way round.
#define ANIMZ_COMMANDS(X)                                                                \
  X(import, "import clips (glTF, BVH, ACL sjson) and print joints, frames and raw size") \
  X(compress, "compress clips into .animz files under an error bound")                   \
  X(info, "show what an .animz file holds: sections, bit rates, per-joint tracks")       \
  X(verify, "measure an .animz file's error against its source clip")                    \
  X(play, "play an .animz file in real time (streaming) and print its counters")         \
  X(decompress, "decode an .animz file to .acl.sjson or glTF")

namespace animz::cli {

#define ANIMZ_DECLARE(name, summary) int cmd_##name(std::span<const std::string> args);
ANIMZ_COMMANDS(ANIMZ_DECLARE)
#undef ANIMZ_DECLARE

namespace {

struct Command {
  std::string_view name;
  std::string_view summary;
  int (*run)(std::span<const std::string> args);
};

#define ANIMZ_ENTRY(name, summary) Command{#name, summary, &cmd_##name},
constexpr Command kCommands[] = {ANIMZ_COMMANDS(ANIMZ_ENTRY)};
#undef ANIMZ_ENTRY

const Command* find_command(std::string_view name) {
  for (const Command& c : kCommands)
    if (c.name == name) return &c;
  return nullptr;
}

void print_usage(std::ostream& out) {
  out << "usage: animz COMMAND [ARGS...]\n"
         "       animz COMMAND --help      usage of one command\n"
         "       animz --version           the version\n\n"
         "animz compresses skeletal animation clips. Commands:\n";
  size_t width = 0;
  for (const Command& c : kCommands) width = std::max(width, c.name.size());
  for (const Command& c : kCommands)
    out << "  " << c.name << std::string(width - c.name.size() + 3, ' ') << c.summary << "\n";
  out << "\nExit codes: 0 ok, 1 failure (bad input, failed write), 2 wrong command line, 3 bound broken (verify).\n"
         "Lengths are in mm everywhere. docs/cli.md has a worked example and the JSON and CSV fields.\n";
}

}  // namespace
}  // namespace animz::cli

int main(int argc, char** argv) {
  using namespace animz::cli;
  std::vector<std::string> words(argv + 1, argv + argc);
  if (words.empty()) {
    print_usage(std::cerr);
    return kExitUsage;
  }
  if (words[0] == "--version" || words[0] == "version") {
    std::cout << "animz " << version() << "\n";
    return kExitOk;
  }
  if (words[0] == "-h" || words[0] == "--help" || (words[0] == "help" && words.size() == 1)) {
    print_usage(std::cout);
    return kExitOk;
  }
  // "animz help CMD" is "animz CMD --help".
  if (words[0] == "help") words = {words[1], "--help"};
  const Command* c = find_command(words[0]);
  if (!c) {
    std::cerr << "animz: unknown command '" << words[0] << "'\n\n";
    print_usage(std::cerr);
    return kExitUsage;
  }
  // Commands report their own errors; this catches what slips through, such as std::bad_alloc.
  return run_guarded(std::string(c->name), [&] { return c->run(std::span(words).subspan(1)); });
}
