// The programs' one command-line parser (codex/io/command_line.hpp): every kind of option read as
// declared, the last of a repeated option kept, --help wherever it stands, and each kind of bad
// argument refused with the argument named.
#include <codex/io/command_line.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using codex::Error;
using codex::io::CommandLine;

struct Parsed {
  bool resume = false, render = true;
  int trials = 50;
  std::uint64_t seed = 1;
  std::optional<long long> candidate;
  double timeout = 60;
  std::string task, robot = "panda", custom;
  std::filesystem::path out = "out";
  std::optional<std::vector<double>> base;
  CommandLine cli;
  Parsed() {
    cli.flag("--resume", resume)
        .flag("--no-render", render, false)
        .integer("--trials", trials, 1, 100)
        .integer("--seed", seed, 0, std::numeric_limits<long long>::max())
        .integer("--candidate", candidate, 0, 9)
        .number("--timeout", timeout, 0.1, 3600)
        .text("--task", task)
        .choice("--robot", robot, {"panda", "floating", "fixed"})
        .path("--out", out)
        .numbers("--base", base, 3)
        .custom("--even", [this](const std::string& v) {
          if (v.size() % 2)
            throw Error("--even needs an even number of characters (got '" + v + "')");
          custom = v;
        });
  }
  bool parse(std::vector<std::string> args) {
    args.insert(args.begin(), "program");
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    return cli.parse(static_cast<int>(argv.size()), argv.data());
  }
};

std::string refusal(std::vector<std::string> args) {
  Parsed p;
  try {
    p.parse(std::move(args));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CommandLine, ReadsEveryKindOfOptionAsDeclared) {
  Parsed p;
  ASSERT_TRUE(p.parse({"--resume", "--no-render", "--trials",   "7",         "--seed",
                       "18446744", "--candidate", "3",          "--timeout", "2.5",
                       "--task",   "spray_plant", "--robot",    "floating",  "--out",
                       "a/b",      "--base",      "0.1,-0.2,0", "--even",    "ab"}));
  EXPECT_TRUE(p.resume);
  EXPECT_FALSE(p.render);
  EXPECT_EQ(p.trials, 7);
  EXPECT_EQ(p.seed, 18446744u);
  EXPECT_EQ(p.candidate, 3);
  EXPECT_DOUBLE_EQ(p.timeout, 2.5);
  EXPECT_EQ(p.task, "spray_plant");
  EXPECT_EQ(p.robot, "floating");
  EXPECT_EQ(p.out, std::filesystem::path("a/b"));
  EXPECT_EQ(p.base, (std::vector<double>{0.1, -0.2, 0.0}));
  EXPECT_EQ(p.custom, "ab");
  for (const char* name : {"--resume", "--no-render", "--trials", "--base", "--even"})
    EXPECT_TRUE(p.cli.given(name)) << name;
}

TEST(CommandLine, LeavesWhatIsNotGivenAtItsDefaultAndKeepsTheLastOfARepeatedOption) {
  Parsed p;
  ASSERT_TRUE(p.parse({"--trials", "5", "--task", "a", "--trials", "9"}));
  EXPECT_EQ(p.trials, 9);
  EXPECT_EQ(p.seed, 1u);
  EXPECT_FALSE(p.candidate.has_value());
  EXPECT_FALSE(p.base.has_value());
  EXPECT_EQ(p.robot, "panda");
  EXPECT_TRUE(p.cli.given("--trials"));
  EXPECT_FALSE(p.cli.given("--seed"));
  // A second parse forgets what the first saw.
  ASSERT_TRUE(p.parse({}));
  EXPECT_FALSE(p.cli.given("--trials"));
}

TEST(CommandLine, StopsAtHelpWhereverItStands) {
  Parsed p;
  EXPECT_FALSE(p.parse({"--trials", "4", "--help", "--trials", "not a number", "--nonsense"}));
  EXPECT_EQ(p.trials, 4);
  Parsed q;
  EXPECT_FALSE(q.parse({"-h"}));
}

TEST(CommandLine, RefusesBadArgumentsNamingThem) {
  const auto refused = [](std::vector<std::string> args, const std::string& needle) {
    const std::string why = refusal(args);
    EXPECT_NE(why.find(needle), std::string::npos) << "'" << why << "' lacks '" << needle << "'";
  };
  refused({"--trails", "5"}, "unknown argument '--trails'");
  refused({"resume"}, "unknown argument 'resume'");
  refused({"--trials"}, "--trials needs a value");
  refused({"--trials", "2.9"}, "--trials needs an integer in [1, 100] (got '2.9')");
  refused({"--trials", "0"}, "--trials must be in [1, 100] (got '0')");
  refused({"--trials", ""}, "--trials needs an integer");
  refused({"--candidate", "12abc"}, "--candidate needs an integer");
  refused({"--seed", "-1"}, "--seed must be in [0, ");
  refused({"--timeout", "nan"}, "--timeout needs a finite number");
  refused({"--timeout", "0"}, "--timeout must be in [0.1, 3600]");
  refused({"--robot", "Panda"}, "--robot must be panda, floating or fixed (got 'Panda')");
  refused({"--base", "0.1,0.2"}, "--base needs 3 comma-separated numbers");
  refused({"--even", "abc"}, "--even needs an even number of characters (got 'abc')");
  // A value is taken as it stands, even when it looks like an option.
  Parsed p;
  ASSERT_TRUE(p.parse({"--task", "--resume"}));
  EXPECT_EQ(p.task, "--resume");
  EXPECT_FALSE(p.resume);
}

TEST(CommandLine, TakesOneArgumentThatIsNotAnOptionWhenItHasOne) {
  bool b = false;
  std::string file = "unset";
  CommandLine cli;
  cli.flag("--b", b).positional("input file", file);
  const auto parse = [&](std::vector<const char*> args) {
    args.insert(args.begin(), "program");
    return cli.parse(static_cast<int>(args.size()), args.data());
  };
  EXPECT_TRUE(parse({"--b", "contacts.csv"}));
  EXPECT_EQ(file, "contacts.csv");
  EXPECT_TRUE(b);
  EXPECT_TRUE(parse({"-"}));
  EXPECT_EQ(file, "-");
  try {
    parse({"a.csv", "b.csv"});
    ADD_FAILURE() << "took two files";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than one input file given"), std::string::npos);
  }
  EXPECT_THROW(parse({"-x"}), Error);
  EXPECT_THROW(cli.positional("another", file), Error);
  // Without a positional, a bare word is an unknown argument (Parsed has none).
  EXPECT_NE(refusal({"contacts.csv"}).find("unknown argument 'contacts.csv'"), std::string::npos);
}

TEST(CommandLine, RefusesADeclarationThatCannotBeParsed) {
  bool b = false;
  int n = 0;
  std::string s;
  CommandLine cli;
  cli.flag("--x", b);
  EXPECT_THROW(cli.flag("--x", b), Error);
  EXPECT_THROW(cli.flag("x", b), Error);
  EXPECT_THROW(cli.flag("--", b), Error);
  EXPECT_THROW(cli.flag("--help", b), Error);
  EXPECT_THROW(cli.integer("--n", n, 5, 4), Error);
  EXPECT_THROW(cli.choice("--c", s, {}), Error);
  EXPECT_THROW(cli.custom("--f", nullptr), Error);
}

}  // namespace
