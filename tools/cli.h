// animz command line: the one argument parser of `animz CMD`, animz-view and the benchmarks, so that options,
// --help and error messages look the same everywhere.
//
//   animz::cli::Parser p("import", "FILE... [options]", "Imports clips and prints their size.");
//   std::vector<std::string> files;
//   float rate = 0;
//   p.positional("FILE", "glTF, BVH or ACL sjson file", &files, 1);
//   p.number("--sample-rate", "HZ", "a rate in Hz", "resampling rate for glTF", &rate, cli::Positive);
//   if (auto code = p.parse(args)) return *code;  // --help (0) or a usage error (2), already printed
//
// The tokenizing (--name=value, --name value, "--", "-" as an operand, negative numbers as values, repeated
// options) is CLI11's (tools/cli.cpp, the only file that includes it: CLI11 costs ~15 s of compile time per
// file). What stays here is what CLI11 does not say our way: numbers read with from_chars (no locale, no
// trailing text, finite), bounds with messages naming the unit, and the help layout.
//
// Exit codes of every command: 0 success, 1 the command failed (bad input file, ...), 2 the command line is
// wrong, 3 verify measured an error above the bound.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

namespace animz::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitBoundBroken = 3;

// The project's version, as `animz --version` prints it (CMake's project(VERSION)).
const char* version();

// A wrong command line; its message is printed after "animz CMD: ".
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum Bound { Any, Positive, NonNegative };

// Parses the whole of text as a number of type T (float, double or an integer), or returns nullopt.
// from_chars, unlike strtod, ignores the locale and rejects leading blanks, so "1,5" and " 3" are errors.
template <typename T>
std::optional<T> parse_number(std::string_view text) {
  static_assert(std::is_arithmetic_v<T>);
  if (text.empty()) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);  // from_chars refuses '+'; people write it
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  if constexpr (std::is_floating_point_v<T>)
    if (!std::isfinite(value)) return std::nullopt;
  return value;
}

// Splits "a,b,,c" into {"a", "b", "c"}.
std::vector<std::string> split_list(std::string_view text, char sep = ',');

class Parser {
 public:
  // command: "import", or a program's own name ("animz-view", "animz_bench_runtime": any name starting with
  // "animz"); synopsis: what follows it in the usage line; description: a paragraph.
  Parser(std::string command, std::string synopsis, std::string description);

  const std::string& command() const { return command_; }
  // The name usage and errors begin with: "animz import", or the program's own name.
  std::string prefix() const;

  // --name: sets *out to true.
  void flag(std::string name, std::string help, bool* out);
  // --name: calls fn.
  void flag(std::string name, std::string help, std::function<void()> fn);

  // --name VALUE: any string; the last one given wins.
  void text(std::string name, std::string meta, std::string help, std::string* out);

  // --name VALUE: one of `choices`.
  void choice(std::string name, std::string meta, std::string help, std::vector<std::string> choices,
              std::string* out);

  // --name A,B,C: appends each item; may be given more than once.
  void list(std::string name, std::string meta, std::string help, std::vector<std::string>* out);

  // --name VALUE: fn(value) for every occurrence, in order; fn throws UsageError for a bad value.
  void option(std::string name, std::string meta, std::string help, std::function<void(const std::string&)> fn);

  // --name N: a number. `what` completes "--name expects ...", e.g. "a number in mm" or "a whole number".
  template <typename T>
  void number(std::string name, std::string meta, std::string what, std::string help, T* out, Bound bound = Any) {
    const std::string opt = name;
    option(std::move(name), std::move(meta), std::move(help), [opt, what = std::move(what), out, bound](const std::string& v) {
      *out = number_of<T>(opt, what, v, bound);
    });
  }

  // Reads v as a T for option opt, or throws UsageError "opt expects <what>[ bound], got 'v'".
  template <typename T>
  static T number_of(const std::string& opt, const std::string& what, const std::string& v, Bound bound = Any) {
    const std::optional<T> x = parse_number<T>(v);
    if (!x) throw UsageError(opt + " expects " + what + ", got '" + v + "'");
    if (bound == Positive && !(*x > T(0))) throw UsageError(opt + " expects " + what + " greater than 0, got '" + v + "'");
    if constexpr (std::is_signed_v<T>)  // unsigned: from_chars already refused a '-'
      if (bound == NonNegative && *x < T(0)) throw UsageError(opt + " expects " + what + " of at least 0, got '" + v + "'");
    return *x;
  }

  // Operands (arguments that are not options), in order; at least `min` of them.
  void positional(std::string meta, std::string help, std::vector<std::string>* out, size_t min = 0);

  // Parses args (the words after the command name). Returns nullopt to go on, or the exit code to return now:
  // 0 after printing usage for -h/--help, 2 after printing a usage error to stderr. Options are applied in the
  // order they were declared; -h anywhere asks for help, even after an error.
  std::optional<int> parse(std::span<const std::string> args);
  // The same over main's argv (argv[0] is skipped).
  std::optional<int> parse(int argc, char** argv);

  std::string usage() const;

  // Prints "<prefix>: message" and the --help hint to stderr; returns kExitUsage.
  int usage_error(const std::string& message) const;

 private:
  struct Option {
    std::string name, meta, help;
    std::function<void(const std::string&)> apply;  // for a flag: called with ""
    bool takes_value;
  };
  struct Positional {
    std::string meta, help;
    std::vector<std::string>* out;
    size_t min;
  };

  void parse_or_throw(std::span<const std::string> args);

  std::string command_, synopsis_, description_;
  std::vector<Option> options_;
  std::optional<Positional> positional_;
};

// Runs body, turning any exception into "animz CMD: message" on stderr and exit code 1, so that no command
// ends in std::terminate on a bad file.
int run_guarded(const std::string& command, const std::function<int()>& body);

}  // namespace animz::cli
