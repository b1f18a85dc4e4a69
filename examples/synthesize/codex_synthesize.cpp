// codex-synthesize: functional grasp candidates for the LEAP hand on an object, as JSON.
//
//   codex-synthesize --object sphere:R | box:HX,HY,HZ | cylinder:R,HALF_HEIGHT |
//   capsule:R,HALF_LENGTH
//                    | mesh:PATH[,SCALE]
//                    [--p-act X,Y,Z --d-act X,Y,Z [--fingers index,middle,ring,thumb]
//                     [--hold-without-actuation-finger]]
//                    [--count N] [--seed S] [--threads T] [--table-height Z] [--out FILE]
//
// Sizes are metres (half extents for boxes); a mesh is OBJ or STL, scaled by SCALE (default 1).
// With
// --p-act the candidates press the actuation point along --d-act (the inward surface normal) with
// one of --fingers (default index); with --hold-without-actuation-finger, force closure (and l*,
// l_bar) is taken over the other three fingertips. The JSON goes to stdout, or atomically to FILE
// with --out.
#include <codex/atomic_file.hpp>
#include <codex/geometry/mesh_sdf.hpp>
#include <codex/io/arguments.hpp>
#include <codex/io/run_files.hpp>
#include <codex/io/utf8.hpp>
#include <codex/synthesis/synthesizer.hpp>

#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>

namespace {

using Json = nlohmann::json;

constexpr const char* kUsage =
    "usage: codex-synthesize --object sphere:R|box:HX,HY,HZ|cylinder:R,HH|capsule:R,HL|"
    "mesh:PATH[,SCALE]\n"
    "       [--p-act X,Y,Z --d-act X,Y,Z [--fingers index,middle,ring,thumb]\n"
    "        [--hold-without-actuation-finger]] [--count N] [--seed S]\n"
    "       [--threads T] [--table-height Z] [--out FILE]\n"
    "\n"
    "Functional grasp candidates for the LEAP hand on an object (Eq. 1 of CoDex), as JSON with the\n"
    "candidate fields every codex program reads (T_object_palm, q_motor_order, actuation_finger;\n"
    "codex-demo --candidates FILE takes this output). Sizes in metres; a mesh is OBJ or STL.\n"
    "Exit status: 0 with at least one candidate, 3 when none was found (the JSON says why),\n"
    "1 on bad input, 2 on bad arguments.\n";

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "codex-synthesize: " << message << "\n" << kUsage;
  std::exit(2);
}

codex::Vector3 vector3(const std::string& text, const std::string& what) {
  const auto v = codex::io::parse_number_list_argument(what, text, 3);
  return {v[0], v[1], v[2]};
}

Json vec(const codex::Vector3& v) { return {v.x(), v.y(), v.z()}; }

struct Outcome {
  Json json;
  bool found = false;
};

template <typename Object>
Outcome run(const Object& object, const Eigen::AlignedBox3d& bounds,
            const std::optional<codex::ActuationSpec>& act, const codex::SynthesisOptions& options,
            const std::string& object_text) {
  const codex::LeapHand hand;
  codex::FunctionalGraspSynthesizer<Object> synth(hand, object, bounds, act, options);
  const auto result = synth.run([](const codex::SynthesisStats& s, int found) {
    std::cerr << "codex-synthesize: " << s.attempts << " attempts, " << found << " candidates, "
              << s.total_time_s << " s\n";
  });
  Json list = Json::array();
  for (const auto& c : result.candidates) {
    codex::PrimitiveCandidate pc;
    pc.T_object_palm = c.T_object_palm;
    pc.q = c.q;
    pc.actuation_finger = c.actuation_finger;
    Json j = codex::io::candidate_json(pc);
    Json contacts = Json::array();
    for (std::size_t k = 0; k < c.contacts.size(); ++k)
      contacts.push_back({{"finger", codex::leap_finger_name(static_cast<codex::LeapFinger>(k))},
                          {"p", vec(c.contacts[k].p_object)},
                          {"n", vec(c.contacts[k].n_object)}});
    j["contacts"] = contacts;
    j["l_star"] = c.l_star;
    j["l_bar"] = c.l_bar;
    j["worst_constraint"] = c.constraints.worst();
    j["solve_time_s"] = c.solve_time_s;
    j["attempt"] = c.attempt;
    list.push_back(j);
  }
  Outcome out;
  out.found = !result.candidates.empty();
  out.json = {{"object", codex::io::sanitize_utf8(object_text)},
              {"hand", "leap"},
              {"candidates", list},
              {"stats",
               {{"attempts", result.stats.attempts},
                {"solver_converged", result.stats.solver_converged},
                {"feasible", result.stats.feasible},
                {"duplicates", result.stats.duplicates},
                {"total_time_s", result.stats.total_time_s}}},
              {"reason", codex::io::sanitize_utf8(result.reason)}};
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string object_arg, out_path;
  std::optional<codex::Vector3> p_act, d_act;
  std::vector<codex::LeapFinger> fingers = {codex::LeapFinger::kIndex};
  bool hold_without_actuation_finger = false;
  codex::SynthesisOptions options;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto value = [&]() -> std::string {
        if (i + 1 >= argc) usage(a + " needs a value");
        return argv[++i];
      };
      if (a == "--help" || a == "-h") {
        std::cout << kUsage;
        return 0;
      } else if (a == "--object")
        object_arg = value();
      else if (a == "--p-act")
        p_act = vector3(value(), "--p-act");
      else if (a == "--d-act")
        d_act = vector3(value(), "--d-act");
      else if (a == "--fingers") {
        fingers.clear();
        std::stringstream in(value());
        std::string f;
        while (std::getline(in, f, ',')) {
          const auto finger = codex::leap_finger_from_name(f);
          if (!finger) usage("unknown finger '" + f + "' (index, middle, ring, thumb)");
          fingers.push_back(*finger);
        }
        if (fingers.empty()) usage("--fingers needs at least one finger");
      } else if (a == "--hold-without-actuation-finger")
        hold_without_actuation_finger = true;
      else if (a == "--count")
        options.candidates_wanted =
            static_cast<int>(codex::io::parse_integer_argument(a, value(), 1, 10000));
      else if (a == "--seed")
        options.seed = static_cast<std::uint64_t>(codex::io::parse_integer_argument(
            a, value(), 0, std::numeric_limits<long long>::max()));
      else if (a == "--threads")
        options.num_threads =
            static_cast<int>(codex::io::parse_integer_argument(a, value(), 0, 1024));
      else if (a == "--table-height")
        options.problem.table_height_m = codex::io::parse_number_argument(a, value(), -10, 10);
      else if (a == "--out")
        out_path = value();
      else
        usage("unknown argument '" + a + "'");
    }
  } catch (const codex::Error& e) {
    usage(e.what());
  }
  if (object_arg.empty()) usage("--object is required");
  if (p_act.has_value() != d_act.has_value()) usage("--p-act and --d-act go together");
  std::optional<codex::ActuationSpec> act;
  if (hold_without_actuation_finger && !p_act)
    usage("--hold-without-actuation-finger needs --p-act and --d-act");
  if (p_act) act = codex::ActuationSpec{*p_act, *d_act, fingers, hold_without_actuation_finger};
  if (!out_path.empty() && std::filesystem::is_directory(out_path))
    usage("--out '" + out_path + "' is a directory; give a file name");
  try {
    const auto colon = object_arg.find(':');
    if (colon == std::string::npos) usage("--object must be KIND:SIZES");
    const std::string kind = object_arg.substr(0, colon), spec = object_arg.substr(colon + 1);
    Outcome outcome;
    if (kind == "mesh") {
      const auto comma = spec.rfind(',');
      double scale = 1.0;
      std::string path = spec;
      if (comma != std::string::npos && codex::detail::parse_number(spec.substr(comma + 1), scale))
        path = spec.substr(0, comma);
      if (!(scale > 0)) usage("mesh scale must be positive");
      codex::TriangleMesh mesh = codex::load_mesh(path);
      for (auto& v : mesh.vertices) v *= scale;
      const codex::MeshSdf sdf(mesh, path);
      outcome = run(sdf, mesh.bounds(), act, options, object_arg);
    } else {
      std::vector<double> s;
      try {
        std::size_t n = 1;
        for (char c : spec) n += c == ',';
        s = codex::io::parse_number_list_argument("--object " + kind, spec, n);
      } catch (const codex::Error& e) {
        usage(e.what());
      }
      const auto need = [&](std::size_t n) {
        if (s.size() != n) usage("--object " + kind + " needs " + std::to_string(n) + " sizes");
      };
      if (kind == "sphere") {
        need(1);
        outcome = run(
            codex::Sphere(s[0]),
            Eigen::AlignedBox3d(codex::Vector3::Constant(-s[0]), codex::Vector3::Constant(s[0])),
            act, options, object_arg);
      } else if (kind == "box") {
        need(3);
        const codex::Vector3 h(s[0], s[1], s[2]);
        outcome = run(codex::Box(h), Eigen::AlignedBox3d(-h, h), act, options, object_arg);
      } else if (kind == "cylinder") {
        need(2);
        outcome = run(codex::Cylinder(s[0], s[1]),
                      Eigen::AlignedBox3d(codex::Vector3(-s[0], -s[0], -s[1]),
                                          codex::Vector3(s[0], s[0], s[1])),
                      act, options, object_arg);
      } else if (kind == "capsule") {
        need(2);
        outcome = run(codex::Capsule(s[0], s[1]),
                      Eigen::AlignedBox3d(codex::Vector3(-s[0], -s[0], -s[1] - s[0]),
                                          codex::Vector3(s[0], s[0], s[1] + s[0])),
                      act, options, object_arg);
      } else {
        usage("unknown object kind '" + kind + "'");
      }
    }
    const std::string text = outcome.json.dump(2) + "\n";
    if (out_path.empty())
      std::cout << text;
    else
      codex::write_file_atomically(out_path, text);
    if (!outcome.found) {
      std::cerr << "codex-synthesize: no candidate found: "
                << outcome.json["reason"].get<std::string>() << "\n";
      return 3;
    }
  } catch (const codex::Error& e) {
    std::cerr << "codex-synthesize: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
