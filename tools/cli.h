// animz command line: the argument parser every `animz CMD` shares, so that options, --help, and error
// messages look the same in every command.
//
//   animz::cli::Parser p("import", "FILE... [options]", "Imports clips and prints their size.");
//   std::vector<std::string> files;
//   float rate = 0;
//   p.positional("FILE", "glTF, BVH or ACL sjson file", &files, 1);
//   p.number("--sample-rate", "HZ", "a rate in Hz", "resampling rate for glTF", &rate, cli::Positive);
//   if (auto code = p.parse(args)) return *code;  // --help (0) or a usage error (2), already printed
//
// Exit codes: 0 success, 1 the command failed (bad input file, ...), 2 the command line is wrong.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <optional>
#include <span>
#include <sstream>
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
inline std::vector<std::string> split_list(std::string_view text, char sep = ',') {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(sep, start);
    if (end == std::string_view::npos) end = text.size();
    if (end > start) out.emplace_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

class Parser {
 public:
  // command: "import"; synopsis: what follows "animz import" in the usage line; description: a paragraph.
  Parser(std::string command, std::string synopsis, std::string description)
      : command_(std::move(command)), synopsis_(std::move(synopsis)), description_(std::move(description)) {}

  const std::string& command() const { return command_; }

  // --name: sets *out to true.
  void flag(std::string name, std::string help, bool* out) {
    add({std::move(name), "", std::move(help), [out](const std::string&) { *out = true; }, false});
  }

  // --name VALUE: any string.
  void text(std::string name, std::string meta, std::string help, std::string* out) {
    add({std::move(name), std::move(meta), std::move(help), [out](const std::string& v) { *out = v; }, true});
  }

  // --name A,B,C: appends each item; may be given more than once.
  void list(std::string name, std::string meta, std::string help, std::vector<std::string>* out) {
    add({std::move(name), std::move(meta), std::move(help),
         [out](const std::string& v) {
           for (std::string& item : split_list(v)) out->push_back(std::move(item));
         },
         true});
  }

  // --name N: a number. `what` completes "--name expects ...", e.g. "a number in mm" or "a whole number".
  template <typename T>
  void number(std::string name, std::string meta, std::string what, std::string help, T* out, Bound bound = Any) {
    const std::string opt = name;
    add({std::move(name), std::move(meta), std::move(help),
         [opt, what = std::move(what), out, bound](const std::string& v) {
           const std::optional<T> x = parse_number<T>(v);
           if (!x) throw UsageError(opt + " expects " + what + ", got '" + v + "'");
           if (bound == Positive && !(*x > T(0)))
             throw UsageError(opt + " expects " + what + " greater than 0, got '" + v + "'");
           if constexpr (std::is_signed_v<T>)  // unsigned: from_chars already refused a '-'
             if (bound == NonNegative && *x < T(0))
               throw UsageError(opt + " expects " + what + " of at least 0, got '" + v + "'");
           *out = *x;
         },
         true});
  }

  // Operands (arguments that are not options), in order; at least `min` of them.
  void positional(std::string meta, std::string help, std::vector<std::string>* out, size_t min = 0) {
    positional_ = Positional{std::move(meta), std::move(help), out, min};
  }

  // Parses args (the words after the command name). Returns nullopt to go on, or the exit code to return now:
  // 0 after printing usage for -h/--help, 2 after printing a usage error to stderr.
  std::optional<int> parse(std::span<const std::string> args) {
    try {
      parse_or_throw(args);
      return std::nullopt;
    } catch (const HelpRequested&) {
      std::cout << usage();
      return kExitOk;
    } catch (const UsageError& e) {
      std::cerr << "animz " << command_ << ": " << e.what() << "\n(see 'animz " << command_ << " --help')\n";
      return kExitUsage;
    }
  }

  std::string usage() const {
    std::ostringstream s;
    s << "usage: animz " << command_ << ' ' << synopsis_ << "\n\n" << description_ << "\n";
    if (positional_) s << "\n  " << pad(positional_->meta, 28) << positional_->help << "\n";
    s << "\noptions:\n";
    for (const Option& o : options_) s << "  " << pad(o.name + (o.meta.empty() ? "" : " " + o.meta), 28) << o.help << "\n";
    s << "  " << pad("-h, --help", 28) << "print this help\n";
    return s.str();
  }

 private:
  struct HelpRequested {};
  struct Option {
    std::string name, meta, help;
    std::function<void(const std::string&)> apply;
    bool takes_value;
  };
  struct Positional {
    std::string meta, help;
    std::vector<std::string>* out;
    size_t min;
  };

  static std::string pad(std::string s, size_t width) {
    if (s.size() + 2 > width) return s + "\n" + std::string(width + 2, ' ');
    s.resize(width, ' ');
    return s;
  }

  void add(Option o) { options_.push_back(std::move(o)); }

  const Option* find(std::string_view name) const {
    for (const Option& o : options_)
      if (o.name == name) return &o;
    return nullptr;
  }

  void parse_or_throw(std::span<const std::string> args) {
    size_t operands = 0;
    bool options_done = false;
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (!options_done && (a == "-h" || a == "--help")) throw HelpRequested{};
      if (!options_done && a == "--") {
        options_done = true;
        continue;
      }
      // "-" alone is an operand (stdin, by convention), and so is a negative number such as "-3".
      const bool looks_like_option = a.size() > 1 && a[0] == '-' && !parse_number<double>(a);
      if (options_done || !looks_like_option) {
        if (!positional_) throw UsageError("unexpected argument '" + a + "'");
        positional_->out->push_back(a);
        ++operands;
        continue;
      }
      // --name=value or --name value.
      const size_t eq = a.find('=');
      const std::string name = a.substr(0, eq);
      const Option* o = find(name);
      if (!o) throw UsageError("unknown option '" + name + "'");
      if (!o->takes_value) {
        if (eq != std::string::npos) throw UsageError(name + " takes no value");
        o->apply("");
        continue;
      }
      if (eq != std::string::npos) {
        o->apply(a.substr(eq + 1));
      } else {
        if (i + 1 >= args.size()) throw UsageError(name + " needs a value (" + o->meta + ")");
        o->apply(args[++i]);
      }
    }
    if (positional_ && operands < positional_->min)
      throw UsageError(positional_->min == 1 ? "expected at least one " + positional_->meta
                                             : "expected at least " + std::to_string(positional_->min) + " " +
                                                   positional_->meta + " arguments");
  }

  std::string command_, synopsis_, description_;
  std::vector<Option> options_;
  std::optional<Positional> positional_;
};

// Runs body, turning any exception into "animz CMD: message" on stderr and exit code 1, so that no command
// ends in std::terminate on a bad file.
inline int run_guarded(const std::string& command, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << "animz " << command << ": " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace animz::cli
