// The tools' command line: each option is declared once, bound to the field it sets, with
// its type (the field's), unit, range and help; the field's value before parsing is the
// default. `--help` is generated from the declarations; an unknown option, a value that is
// not of the option's type and a value out of its range are refused with the option named
// and exit status 2. A thin layer over CLI11 (Debian libcli11-dev) so that every tool reads
// and reports its options the same way.
//
//   parallax::cli::Cli cli("parallax-x", "what the tool does");
//   cli::value(cli.app(), "--timeout-s", o.timeout_s, "mission time limit", {.unit = "s", .min =
//   0}); cli::flag(cli.app(), "--quiet", o.quiet, "no progress output"); if (const auto exit =
//   cli.parse(argc, argv)) return *exit;
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace parallax::cli {

// What --help says about a value option besides its help sentence.
struct Spec {
  const char* unit = "";        // "s", "m", "ticks": shown as "[s]"
  std::optional<double> min{};  // inclusive bounds, checked on the parsed value
  std::optional<double> max{};
  std::optional<double> above{};  // exclusive lower bound (a rate, a duration that must pass)
  const char* metavar = "";       // the value's placeholder in --help (default: INT, NUM, TEXT)
  // The default as --help shows it; empty: the bound field's value before parsing ("" for an
  // empty string: no default shown). For defaults that are computed later.
  const char* default_text = "";
};

// One program's command line (the root of CLI11's App tree; subcommands via command()).
class Cli {
 public:
  Cli(std::string program, std::string about);
  CLI::App& app() { return app_; }
  const std::string& program() const { return program_; }
  // A subcommand (parallax-dqn train-dqn ...); its options are declared on the App returned.
  CLI::App& command(const std::string& name, const std::string& about);
  // Parses the command line and runs the declarations' setters. Returns nothing when the tool
  // should go on; otherwise the exit status: 0 after --help (printed to stdout), 2 after a
  // refused command line (the reason, naming the option, on stderr).
  std::optional<int> parse(int argc, const char* const* argv);
  std::optional<int> parse(int argc, char** argv) {
    return parse(argc, const_cast<const char* const*>(argv));
  }
  // "PROGRAM: error: MESSAGE" on stderr; returns 1 (a run that could not be done).
  int fail(const std::string& message) const;

 private:
  std::string program_;
  CLI::App app_;
};

namespace detail {

// Description lines fit 100 columns beside the 34-column option names.
inline constexpr std::size_t kDescriptionWidth = 64;

std::string describe(const std::string& help, const Spec& spec, const std::string& default_text);
std::string wrap(const std::string& text, std::size_t width);
std::string format_default(double v);
CLI::Validator range_check(const Spec& spec);
CLI::Validator integer_check(bool is_signed);
CLI::Validator number_check();

template <class T>
std::string default_of(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(v);
  } else if constexpr (std::is_floating_point_v<T>) {
    return format_default(static_cast<double>(v));
  } else if constexpr (std::is_convertible_v<T, std::string>) {
    return std::string(v).empty() ? std::string{} : "\"" + std::string(v) + "\"";
  } else {
    return {};
  }
}

template <class T>
void check_type(CLI::Option* o) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    o->check(integer_check(std::is_signed_v<T>));
    o->type_name("INT");
  } else if constexpr (std::is_floating_point_v<T>) {
    o->check(number_check());
    o->type_name("NUM");
  } else {
    o->type_name("TEXT");
  }
}

template <class T>
CLI::Option* add_value(CLI::App& app, const std::string& name, std::function<void(const T&)> set,
                       const std::string& help, const Spec& spec, const std::string& dflt) {
  CLI::Option* o = app.add_option_function<T>(
      name, std::move(set),
      describe(help, spec, *spec.default_text != '\0' ? spec.default_text : dflt));
  check_type<T>(o);
  if (spec.min || spec.max || spec.above) o->check(range_check(spec));
  if (*spec.metavar != '\0') o->type_name(spec.metavar);
  return o;
}

}  // namespace detail

// A value option: given, `target` is set to its value; not given, `target` keeps its value,
// which --help shows as the default.
template <class T>
CLI::Option* value(CLI::App& app, const std::string& name, T& target, const std::string& help,
                   const Spec& spec = {}) {
  return detail::add_value<T>(
      app, name, [&target](const T& v) { target = v; }, help, spec, detail::default_of(target));
}

// A value option whose default is decided after parsing (by a preset or another option):
// given, `target` holds its value; not given, it stays empty.
template <class T>
CLI::Option* value(CLI::App& app, const std::string& name, std::optional<T>& target,
                   const std::string& help, const Spec& spec = {}) {
  return detail::add_value<T>(
      app, name, [&target](const T& v) { target = v; }, help, spec, std::string{});
}

// A repeatable option: each occurrence appends its value.
CLI::Option* list(CLI::App& app, const std::string& name, std::vector<std::string>& target,
                  const std::string& help, const Spec& spec = {});

// A value that must be one of `allowed` (the first listed is not implied: `target`'s value
// before parsing is the default).
CLI::Option* choice(CLI::App& app, const std::string& name, std::string& target,
                    const std::vector<std::string>& allowed, const std::string& help);

// A flag: given, `target` becomes `when_given` (true for --x, false for --no-x).
CLI::Option* flag(CLI::App& app, const std::string& name, bool& target, const std::string& help,
                  bool when_given = true);

// The text --help prints after the options (exit statuses, outputs), wrapped to 100 columns.
void footer(CLI::App& app, const std::string& text);

// Whether the option `name` ("--x") was on the command line.
bool given(const CLI::App& app, const std::string& name);

}  // namespace parallax::cli
