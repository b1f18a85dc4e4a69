// codex-grasp-metrics: force-closure metrics of one grasp given as CSV contacts.
//
//   codex-grasp-metrics [--mu MU] [--edges NS] [--torque-scale L] [FILE]
//
// Reads FILE (or standard input): one contact per line, `px,py,pz,nx,ny,nz` or
// `px,py,pz,nx,ny,nz,tx,ty,tz` (object frame, metres; n the inward unit normal, t the direction the
// first friction-pyramid edge leans towards). Blank lines and lines starting with '#' are skipped.
// Prints one JSON object: l_star, l_bar, ferrari_canny (when built with qhull), force_closure.
// A bad line is reported on stderr with its line number, nothing is printed on stdout, exit code 1.
#include <codex/grasp/min_weight.hpp>
#include <codex/io/arguments.hpp>
#include <codex/io/command_line.hpp>
#ifdef CODEX_HAS_QHULL
#include <codex/grasp/ferrari_canny.hpp>
#endif

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Options {
  codex::FrictionModel model;
  std::string path;  // empty = stdin
  bool ferrari_canny = true;
};

constexpr const char* kUsage =
    "usage: codex-grasp-metrics [--mu MU] [--edges NS] [--torque-scale L]\n"
    "                           [--no-ferrari-canny] [FILE]\n"
    "CSV lines px,py,pz,nx,ny,nz[,tx,ty,tz]; prints l_star, l_bar, ferrari_canny, "
    "force_closure as JSON.\n"
    "  --no-ferrari-canny  skip the Ferrari-Canny epsilon (a 6-D hull; at most "
    "2048 wrenches)\n";

std::optional<double> parse_double(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front())))
    text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
    text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() ||
      !std::isfinite(value))
    return std::nullopt;
  return value;
}

Options parse_options(int argc, char** argv) {
  Options options;
  bool no_ferrari_canny = false;
  const auto positive = [](double& target, const char* what) {
    return [&target, what](const std::string& text) {
      const auto v = parse_double(text);
      if (!v || *v <= 0.0) throw codex::Error(what);
      target = *v;
    };
  };
  codex::io::CommandLine cli;
  cli.custom("--mu", positive(options.model.mu, "--mu must be a positive number"))
      .integer("--edges", options.model.num_edges, 3, 1000)
      .custom("--torque-scale", positive(options.model.torque_scale,
                                         "--torque-scale must be a positive length in metres"))
      .flag("--no-ferrari-canny", no_ferrari_canny)
      .positional("input file", options.path);
  codex::io::parse_or_exit(cli, argc, argv, "codex-grasp-metrics", kUsage);
  options.ferrari_canny = !no_ferrari_canny;
  if (options.path == "-") options.path.clear();
  return options;
}

// Parses all contacts; collects every bad line's message rather than stopping at the first.
std::vector<codex::Contact> read_contacts(std::istream& in, std::vector<std::string>& errors) {
  std::vector<codex::Contact> contacts;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<double> values;
    std::string_view rest(line);
    bool bad_number = false;
    while (true) {
      const auto comma = rest.find(',');
      const auto field = rest.substr(0, comma);
      const auto v = parse_double(field);
      if (!v) {
        errors.push_back("line " + std::to_string(number) + ": '" + std::string(field) +
                         "' is not a finite number");
        bad_number = true;
        break;
      }
      values.push_back(*v);
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    if (bad_number) continue;
    if (values.size() != 6 && values.size() != 9) {
      errors.push_back("line " + std::to_string(number) +
                       ": expected 6 or 9 comma-separated values, got " +
                       std::to_string(values.size()));
      continue;
    }
    codex::Contact c;
    c.p_object = codex::Vector3(values[0], values[1], values[2]);
    const codex::Vector3 n(values[3], values[4], values[5]);
    // Text rounds normals; within 1e-3 of unit length they are renormalised, anything else is an
    // error.
    if (std::abs(n.norm() - 1.0) > 1e-3) {
      errors.push_back("line " + std::to_string(number) + ": normal (" + std::to_string(n.x()) +
                       ", " + std::to_string(n.y()) + ", " + std::to_string(n.z()) +
                       ") is not a unit vector");
      continue;
    }
    c.n_object = n.normalized();
    if (values.size() == 9) {
      const codex::Vector3 t(values[6], values[7], values[8]);
      const codex::Vector3 t_perp = t - t.dot(c.n_object) * c.n_object;
      if (t_perp.norm() < 1e-6 * std::max(1.0, t.norm())) {
        errors.push_back("line " + std::to_string(number) +
                         ": tangent is zero or parallel to the normal");
        continue;
      }
      c.tangent_object = t;
    }
    contacts.push_back(c);
  }
  return contacts;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse_options(argc, argv);
  std::vector<std::string> errors;
  std::vector<codex::Contact> contacts;
  if (options.path.empty()) {
    contacts = read_contacts(std::cin, errors);
  } else {
    std::ifstream file(options.path);
    if (!file) {
      std::cerr << "codex-grasp-metrics: cannot open '" << options.path << "'\n";
      return 1;
    }
    contacts = read_contacts(file, errors);
  }
  if (errors.empty() && contacts.empty()) errors.push_back("no contacts in the input");
  if (!errors.empty()) {
    for (const auto& e : errors) std::cerr << "codex-grasp-metrics: " << e << "\n";
    return 1;
  }
  try {
    codex::MinWeightMetric metric(options.model);
    const codex::MinWeightSolution sol = metric.evaluate(contacts);
    std::ostringstream json;
    json << "{\"l_star\": " << json_number(sol.l_star) << ", \"l_bar\": " << json_number(sol.l_bar)
         << ", \"status\": \"" << codex::to_string(sol.status) << "\"";
#ifdef CODEX_HAS_QHULL
    if (options.ferrari_canny) {
      const codex::FerrariCannyOptions fc_options;
      if (metric.wrench_matrix().cols() > fc_options.max_wrenches) {
        std::cerr << "codex-grasp-metrics: " << contacts.size() << " contacts x "
                  << options.model.num_edges << " edges = " << metric.wrench_matrix().cols()
                  << " wrenches, more than the Ferrari-Canny hull takes ("
                  << fc_options.max_wrenches
                  << "); give --no-ferrari-canny to compute l* alone, or fewer --edges\n";
        return 1;
      }
      const auto fc = codex::ferrari_canny_epsilon(metric.wrench_matrix(), fc_options);
      if (fc.status == codex::HullStatus::kNotComputed)
        json << ", \"ferrari_canny\": null, \"ferrari_canny_error\": \"" << fc.error << "\"";
      else
        json << ", \"ferrari_canny\": " << json_number(fc.epsilon);
    }
#endif
    json << ", \"force_closure\": " << (sol.in_force_closure ? "true" : "false")
         << ", \"num_contacts\": " << contacts.size()
         << ", \"num_edges\": " << options.model.num_edges
         << ", \"mu\": " << json_number(options.model.mu) << "}";
    std::cout << json.str() << std::endl;
  } catch (const codex::Error& e) {
    std::cerr << "codex-grasp-metrics: " << codex::message_for_program(e) << "\n";
    return 1;
  }
  return 0;
}
