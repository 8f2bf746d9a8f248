// The argument parser of tools/cli.h over CLI11: CLI11 splits the words into options, values and operands;
// this file declares the options to it, converts and checks values, and words the help and the errors.
#include "cli.h"

#include <CLI/CLI.hpp>

#include <iostream>
#include <sstream>

#ifndef ANIMZ_VERSION
#define ANIMZ_VERSION "unknown"
#endif

namespace animz::cli {

const char* version() { return ANIMZ_VERSION; }

std::vector<std::string> split_list(std::string_view text, char sep) {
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

Parser::Parser(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), description_(std::move(description)) {}

std::string Parser::prefix() const {
  return command_.rfind("animz", 0) == 0 ? command_ : "animz " + command_;
}

void Parser::flag(std::string name, std::string help, bool* out) {
  flag(std::move(name), std::move(help), [out] { *out = true; });
}

void Parser::flag(std::string name, std::string help, std::function<void()> fn) {
  options_.push_back({std::move(name), "", std::move(help), [fn = std::move(fn)](const std::string&) { fn(); }, false});
}

void Parser::text(std::string name, std::string meta, std::string help, std::string* out) {
  option(std::move(name), std::move(meta), std::move(help), [out](const std::string& v) { *out = v; });
}

void Parser::choice(std::string name, std::string meta, std::string help, std::vector<std::string> choices,
                    std::string* out) {
  const std::string opt = name;
  option(std::move(name), std::move(meta), std::move(help), [opt, choices = std::move(choices), out](const std::string& v) {
    for (const std::string& c : choices)
      if (c == v) {
        *out = v;
        return;
      }
    std::string list;
    for (size_t i = 0; i < choices.size(); ++i)
      list += (i == 0 ? "'" : i + 1 == choices.size() ? " or '" : ", '") + choices[i] + "'";
    throw UsageError(opt + " expects " + list + ", got '" + v + "'");
  });
}

void Parser::list(std::string name, std::string meta, std::string help, std::vector<std::string>* out) {
  option(std::move(name), std::move(meta), std::move(help), [out](const std::string& v) {
    for (std::string& item : split_list(v)) out->push_back(std::move(item));
  });
}

void Parser::option(std::string name, std::string meta, std::string help, std::function<void(const std::string&)> fn) {
  options_.push_back({std::move(name), std::move(meta), std::move(help), std::move(fn), true});
}

void Parser::positional(std::string meta, std::string help, std::vector<std::string>* out, size_t min) {
  positional_ = Positional{std::move(meta), std::move(help), out, min};
}

namespace {

std::string pad(std::string s, size_t width) {
  if (s.size() + 2 > width) return s + "\n" + std::string(width + 2, ' ');
  s.resize(width, ' ');
  return s;
}

}  // namespace

std::string Parser::usage() const {
  std::ostringstream s;
  s << "usage: " << prefix() << ' ' << synopsis_
    << "\n\n"
    << description_ << "\n";
  if (positional_) s << "\n  " << pad(positional_->meta, 28) << positional_->help << "\n";
  s << "\noptions:\n";
  for (const Option& o : options_) s << "  " << pad(o.name + (o.meta.empty() ? "" : " " + o.meta), 28) << o.help << "\n";
  s << "  " << pad("-h, --help", 28) << "print this help\n";
  return s.str();
}

int Parser::usage_error(const std::string& message) const {
  std::cerr << prefix() << ": " << message << "\n(see '" << prefix() << " --help')\n";
  return kExitUsage;
}

namespace {
struct HelpRequested {};
}  // namespace

void Parser::parse_or_throw(std::span<const std::string> args) {
  CLI::App app(description_, command_);
  app.set_help_flag();  // ours: -h wins over any error, and the help text is ours
  bool help = false;
  app.add_flag("-h,--help", help);
  std::vector<std::vector<std::string>> values(options_.size());
  std::vector<CLI::Option*> declared(options_.size());
  for (size_t i = 0; i < options_.size(); ++i) {
    const Option& o = options_[i];
    if (o.takes_value)
      declared[i] = app.add_option(o.name, values[i])
                        ->expected(1)
                        // a vector target lets CLI11 take the words after the value too: "-j 1 a.bvh" gave -j both
                        ->allow_extra_args(false)
                        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
                        ->type_name(o.meta);
    else
      declared[i] = app.add_flag(o.name)->disable_flag_override();
  }
  std::vector<std::string> operands;
  if (positional_) app.add_option("operands", operands)->type_name(positional_->meta);

  // Everything after "--" is an operand; CLI11 is given only what comes before (in reverse: it pops words).
  size_t end = 0;
  while (end < args.size() && args[end] != "--") ++end;
  for (size_t i = 0; i < end; ++i)
    if (args[i] == "-h" || args[i] == "--help") throw HelpRequested{};
  std::vector<std::string> words(args.rend() - std::ptrdiff_t(end), args.rend());
  if (end < args.size() && !positional_) throw UsageError("unexpected argument '" + (end + 1 < args.size() ? args[end + 1] : "--") + "'");
  try {
    app.parse(words);
  } catch (const CLI::ExtrasError&) {
    const std::vector<std::string> extra = app.remaining();
    const std::string first = extra.empty() ? "?" : extra.front();
    if (first.size() > 1 && first[0] == '-') {
      const size_t eq = first.find('=');
      throw UsageError("unknown option '" + first.substr(0, eq) + "'");
    }
    throw UsageError("unexpected argument '" + first + "'");
  } catch (const CLI::ArgumentMismatch& e) {
    // "--name: ..." : a value missing, or one given to a flag.
    // CLI11 names the option by its name with or without the dashes, first in the message.
    const std::string what = e.what();
    for (const Option& o : options_) {
      const std::string bare = o.name.substr(o.name.find_first_not_of('-'));
      if (what.rfind(o.name + ":", 0) == 0 || what.rfind(o.name + " ", 0) == 0 || what.rfind(bare + " ", 0) == 0 ||
          what.rfind(bare + ":", 0) == 0) {
        if (o.takes_value) throw UsageError(o.name + " needs a value (" + o.meta + ")");
        throw UsageError(o.name + " takes no value");
      }
    }
    throw UsageError(what);
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  for (size_t i = 0; i < options_.size(); ++i) {
    const Option& o = options_[i];
    if (o.takes_value)
      for (const std::string& v : values[i]) o.apply(v);
    else if (declared[i]->count() > 0)
      o.apply("");
  }
  if (positional_) {
    operands.insert(operands.end(), args.begin() + std::ptrdiff_t(std::min(end + 1, args.size())), args.end());
    for (std::string& w : operands) positional_->out->push_back(std::move(w));
    if (operands.size() < positional_->min)
      throw UsageError(positional_->min == 1 ? "expected at least one " + positional_->meta
                                             : "expected at least " + std::to_string(positional_->min) + " " +
                                                   positional_->meta + " arguments");
  }
}

std::optional<int> Parser::parse(std::span<const std::string> args) {
  try {
    parse_or_throw(args);
    return std::nullopt;
  } catch (const HelpRequested&) {
    std::cout << usage();
    return kExitOk;
  } catch (const UsageError& e) {
    return usage_error(e.what());
  }
}

std::optional<int> Parser::parse(int argc, char** argv) {
  const std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + argc);
  return parse(args);
}

int run_guarded(const std::string& command, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << "animz " << command << ": " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace animz::cli
