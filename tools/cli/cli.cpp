#include "tools/cli/cli.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace parallax::cli {

Cli::Cli(std::string program, std::string about)
    : program_(program), app_(detail::wrap(about, 100)) {
  app_.name(program_);
  // Scripts pass their defaults first and the caller's options after them: the last
  // occurrence of an option wins, as with the hand-written parsers this layer replaced.
  app_.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app_.get_formatter()->column_width(34);
}

CLI::App& Cli::command(const std::string& name, const std::string& about) {
  return *app_.add_subcommand(name, detail::wrap(about, detail::kDescriptionWidth));
}

std::optional<int> Cli::parse(int argc, const char* const* argv) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app_.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app_.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    // The command whose options were refused: the program or its subcommand.
    std::string command = program_;
    for (const CLI::App* a = &app_; !a->get_subcommands().empty();) {
      a = a->get_subcommands().front();
      command += " " + a->get_name();
    }
    std::string message = e.what();
    if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
      // CLI11 lists the extras last first and with their values; name the first one.
      const std::vector<std::string> extras = app_.remaining(true);
      const auto option = std::find_if(extras.begin(), extras.end(),
                                       [](const std::string& a) { return a.rfind('-', 0) == 0; });
      message = option != extras.end() ? "unknown option " + *option
                : !extras.empty()      ? "unexpected argument '" + extras.front() + "'"
                                       : message;
    }
    std::fprintf(stderr, "%s: error: %s\n%s: the options are listed by %s --help\n",
                 program_.c_str(), message.c_str(), program_.c_str(), command.c_str());
    return 2;
  }
  return std::nullopt;
}

int Cli::fail(const std::string& message) const {
  std::fprintf(stderr, "%s: error: %s\n", program_.c_str(), message.c_str());
  return 1;
}

namespace detail {

std::string format_default(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// "0 to 1", ">= 0", "> 0", "<= 5": the range `spec` allows, empty for any value.
std::string range_text(const Spec& spec) {
  std::string lo = spec.above ? "> " + format_default(*spec.above)
                   : spec.min ? ">= " + format_default(*spec.min)
                              : "";
  if (spec.min && spec.max && !spec.above)
    return format_default(*spec.min) + " to " + format_default(*spec.max);
  if (spec.max)
    return lo.empty() ? "<= " + format_default(*spec.max)
                      : lo + ", <= " + format_default(*spec.max);
  return lo;
}

// `text` broken at spaces into lines of at most `width` characters (a longer word stays
// whole); CLI11 indents the lines after the first under the description column.
std::string wrap(const std::string& text, std::size_t width) {
  std::string out, line;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    start = end + 1;
  }
  return out + line;
}

std::string describe(const std::string& help, const Spec& spec, const std::string& default_text) {
  std::string d = help;
  if (*spec.unit != '\0') d += std::string(" [") + spec.unit + "]";
  if (const std::string r = range_text(spec); !r.empty()) d += "; " + r;
  if (!default_text.empty()) d += " (default " + default_text + ")";
  return wrap(d, kDescriptionWidth);
}

CLI::Validator range_check(const Spec& spec) {
  return CLI::Validator(
      [spec](std::string& s) -> std::string {
        const double v = std::strtod(s.c_str(), nullptr);
        const bool ok = (!spec.min || v >= *spec.min) && (!spec.max || v <= *spec.max) &&
                        (!spec.above || v > *spec.above);
        return ok ? std::string{} : "'" + s + "' is out of range (" + range_text(spec) + ")";
      },
      "", "range");
}

CLI::Validator integer_check(bool is_signed) {
  return CLI::Validator(
      [is_signed](std::string& s) -> std::string {
        const char* b = s.c_str();
        const char* e = b + s.size();
        if (b != e && *b == '+') ++b;
        bool ok = b != e;
        if (ok && is_signed) {
          long long v = 0;
          const auto r = std::from_chars(b, e, v);
          ok = r.ec == std::errc{} && r.ptr == e;
        } else if (ok) {
          unsigned long long v = 0;
          const auto r = std::from_chars(b, e, v);
          ok = r.ec == std::errc{} && r.ptr == e;
        }
        return ok ? std::string{} : "'" + s + "' is not an integer";
      },
      "", "integer");
}

CLI::Validator number_check() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        const bool ok = !s.empty() && end == s.c_str() + s.size() && std::isfinite(v);
        return ok ? std::string{} : "'" + s + "' is not a number";
      },
      "", "number");
}

}  // namespace detail

CLI::Option* list(CLI::App& app, const std::string& name, std::vector<std::string>& target,
                  const std::string& help, const Spec& spec) {
  CLI::Option* o = app.add_option_function<std::vector<std::string>>(
      name,
      [&target](const std::vector<std::string>& v) {
        target.insert(target.end(), v.begin(), v.end());
      },
      detail::describe(help + " (repeatable)", spec, ""));
  // One value per occurrence (the next argument, even one that starts with "-"), every
  // occurrence kept in order.
  o->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  o->allow_extra_args(false);
  o->type_name(*spec.metavar != '\0' ? spec.metavar : "TEXT");
  return o;
}

CLI::Option* choice(CLI::App& app, const std::string& name, std::string& target,
                    const std::vector<std::string>& allowed, const std::string& help) {
  std::string names;
  for (const auto& a : allowed)
    names += (names.empty() ? "" : "|") + a;
  CLI::Option* o = app.add_option_function<std::string>(
      name, [&target](const std::string& v) { target = v; },
      detail::describe(help, {}, detail::default_of(target)));
  o->type_name(names);
  o->check(CLI::Validator(
      [allowed, names](std::string& s) -> std::string {
        for (const auto& a : allowed)
          if (s == a) return {};
        return "'" + s + "' is not one of " + names;
      },
      "", "choice"));
  return o;
}

CLI::Option* flag(CLI::App& app, const std::string& name, bool& target, const std::string& help,
                  bool when_given) {
  return app.add_flag_callback(
      name, [&target, when_given]() { target = when_given; },
      detail::wrap(help, detail::kDescriptionWidth));
}

void footer(CLI::App& app, const std::string& text) {
  app.footer(detail::wrap(text, 100));
}

bool given(const CLI::App& app, const std::string& name) {
  return app.count(name) > 0;
}

}  // namespace parallax::cli
