// One command-line parser for every codex program. Each option is declared once with what it
// takes: a flag, a text or a path, an integer or a number within a range, one of a few words, a
// list of numbers, or a value the program checks itself; and at most one argument that is not an
// option (an input file). parse() reads the arguments in order (an option given twice keeps its
// last value, so a script's defaults can be overridden after them) and refuses, naming the
// argument: an unknown option, a missing value, and a value that is not all of a number of the
// wanted kind in range (io/arguments.hpp). --help or -h stops the parse wherever it stands.
//
//   bool resume = false;
//   int trials = 50;
//   io::CommandLine cli;
//   cli.flag("--resume", resume).integer("--trials", trials, 1, 1 << 20);
//   io::parse_or_exit(cli, argc, argv, "codex-demo", kUsage);  // --help: usage, exit 0; bad: 2
#pragma once

#include <codex/error.hpp>
#include <codex/io/arguments.hpp>

#include <algorithm>
#include <concepts>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace codex::io {

class CommandLine {
 public:
  // An option without a value: given, it sets `target` to `value`.
  CommandLine& flag(std::string name, bool& target, bool value = true) {
    return add(std::move(name), false, [&target, value](const std::string&) { target = value; });
  }
  CommandLine& text(std::string name, std::string& target) {
    return add(std::move(name), true, [&target](const std::string& v) { target = v; });
  }
  CommandLine& path(std::string name, std::filesystem::path& target) {
    return add(std::move(name), true, [&target](const std::string& v) { target = v; });
  }
  // The whole value as a base-10 integer in [lo, hi].
  template <std::integral T>
  CommandLine& integer(std::string name, T& target, long long lo, long long hi) {
    check_range(name, lo, hi);
    return add(name, true, [&target, name, lo, hi](const std::string& v) {
      target = static_cast<T>(parse_integer_argument(name, v, lo, hi));
    });
  }
  template <std::integral T>
  CommandLine& integer(std::string name, std::optional<T>& target, long long lo, long long hi) {
    check_range(name, lo, hi);
    return add(name, true, [&target, name, lo, hi](const std::string& v) {
      target = static_cast<T>(parse_integer_argument(name, v, lo, hi));
    });
  }
  // The whole value as a finite number in [lo, hi].
  CommandLine& number(std::string name, double& target, double lo, double hi) {
    return add(name, true, [&target, name, lo, hi](const std::string& v) {
      target = parse_number_argument(name, v, lo, hi);
    });
  }
  // `count` comma-separated finite numbers.
  CommandLine& numbers(std::string name, std::optional<std::vector<double>>& target,
                       std::size_t count) {
    return add(name, true, [&target, name, count](const std::string& v) {
      target = parse_number_list_argument(name, v, count);
    });
  }
  // One of `words`, exactly.
  CommandLine& choice(std::string name, std::string& target, std::vector<std::string> words) {
    if (words.empty()) throw Error("CommandLine: " + name + " has no words to choose from");
    return add(name, true, [&target, name, words](const std::string& v) {
      if (std::find(words.begin(), words.end(), v) == words.end()) {
        std::string list;
        for (std::size_t k = 0; k < words.size(); ++k)
          list += (k == 0 ? "" : k + 1 == words.size() ? " or " : ", ") + words[k];
        throw Error(name + " must be " + list + " (got '" + v + "')");
      }
      target = v;
    });
  }
  // A value the program reads itself; `apply` throws Error to refuse it (the message should name
  // the option).
  CommandLine& custom(std::string name, std::function<void(const std::string&)> apply) {
    if (!apply) throw Error("CommandLine: " + name + " has no function to apply");
    return add(std::move(name), true, std::move(apply));
  }

  // The one argument that is not an option (a file, say): any argument that does not begin with
  // '-', and "-" itself. A second such argument is refused; without this, so is the first.
  CommandLine& positional(std::string what, std::string& target) {
    if (positional_) throw Error("CommandLine: a second positional argument (" + what + ")");
    positional_ = Option{std::move(what), true, [&target](const std::string& v) { target = v; }};
    return *this;
  }

  // Reads argv[1], ..., argv[argc - 1]. Returns false, with nothing after it read, when --help or
  // -h is among them; throws Error naming the argument that is wrong.
  bool parse(int argc, const char* const* argv) {
    given_.clear();
    bool positional_given = false;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i] ? argv[i] : "";
      if (a == "--help" || a == "-h") return false;
      if (positional_ && (a == "-" || a.empty() || a.front() != '-')) {
        if (positional_given) throw Error("more than one " + positional_->name + " given");
        positional_->apply(a);
        positional_given = true;
        continue;
      }
      const auto it = std::find_if(options_.begin(), options_.end(),
                                   [&](const Option& o) { return o.name == a; });
      if (it == options_.end()) throw Error("unknown argument '" + a + "'");
      std::string value;
      if (it->takes_value) {
        if (i + 1 >= argc || argv[i + 1] == nullptr) throw Error(a + " needs a value");
        value = argv[++i];
      }
      it->apply(value);
      given_.push_back(a);
    }
    return true;
  }

  // Whether the last parse() saw the option.
  bool given(std::string_view name) const {
    return std::find(given_.begin(), given_.end(), name) != given_.end();
  }

 private:
  struct Option {
    std::string name;
    bool takes_value;
    std::function<void(const std::string&)> apply;
  };
  CommandLine& add(std::string name, bool takes_value,
                   std::function<void(const std::string&)> apply) {
    if (name.size() < 3 || name.rfind("--", 0) != 0 || name == "--help")
      throw Error("CommandLine: an option's name is --word and not --help (got '" + name + "')");
    if (std::any_of(options_.begin(), options_.end(),
                    [&](const Option& o) { return o.name == name; }))
      throw Error("CommandLine: " + name + " is declared twice");
    options_.push_back({std::move(name), takes_value, std::move(apply)});
    return *this;
  }
  static void check_range(const std::string& name, long long lo, long long hi) {
    if (lo > hi) throw Error("CommandLine: " + name + "'s range is empty");
  }
  std::vector<Option> options_;
  std::optional<Option> positional_;
  std::vector<std::string> given_;
};

// A bad command line: "program: what was wrong" (without codex::Error's own "codex: ") and the
// usage on stderr, exit 2; also for a check made after parsing (options that exclude each other).
[[noreturn]] inline void exit_with_usage(std::string_view program, std::string_view message,
                                         std::string_view usage) {
  if (message.rfind("codex: ", 0) == 0) message.remove_prefix(7);  // the program names itself
  std::cerr << program << ": " << message << "\n" << usage;
  std::exit(2);
}

// What a program's main() does with its command line: --help or -h prints `usage` and exits 0;
// a bad argument prints "program: what was wrong" and the usage to stderr and exits 2.
inline void parse_or_exit(CommandLine& cli, int argc, const char* const* argv,
                          std::string_view program, std::string_view usage) {
  try {
    if (cli.parse(argc, argv)) return;
    std::cout << usage << std::flush;
    std::exit(0);
  } catch (const Error& e) {
    exit_with_usage(program, e.what(), usage);
  }
}

}  // namespace codex::io
