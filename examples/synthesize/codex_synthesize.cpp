// codex-synthesize: functional grasp candidates for a hand (LEAP or Allegro) on an object, as JSON.
//
//   codex-synthesize --object sphere:R | box:HX,HY,HZ | cylinder:R,HALF_HEIGHT |
//   capsule:R,HALF_LENGTH
//                    | mesh:PATH[,SCALE]
//                    [--p-act X,Y,Z --d-act X,Y,Z [--fingers index,middle,ring,thumb]
//                     [--hold-without-actuation-finger]]
//                    [--count N] [--seed S] [--threads T] [--table-height Z] [--out FILE]
//                    [--hand leap|allegro]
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
#include <codex/kinematics/allegro_hand.hpp>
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
    "       [--threads T] [--table-height Z] [--out FILE] [--hand leap|allegro]\n"
    "       [--avoid-finger-collisions]\n"
    "\n"
    "Functional grasp candidates for a hand on an object (Eq. 1 of CoDex), as JSON with the\n"
    "candidate fields every codex program reads (T_object_palm, q_motor_order, actuation_finger;\n"
    "codex-demo --candidates FILE takes LEAP output). Sizes in metres; a mesh is OBJ or STL.\n"
    "--hand: the LEAP right hand (default) or the Allegro right hand; q_motor_order is then in the\n"
    "hand's own joint order, and the file's \"hand\" field says which.\n"
    "--avoid-finger-collisions: no two fingers' capsules may overlap (off by default for now).\n"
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

// What the command line asks for, whatever the hand.
struct Request {
  std::optional<codex::Vector3> p_act, d_act;
  std::vector<std::string> fingers = {"index"};
  bool hold_without_actuation_finger = false;
  codex::SynthesisOptions options;
  std::string object_text;
};

template <typename Hand, typename Object>
Outcome run(const Request& request, const Object& object, const Eigen::AlignedBox3d& bounds) {
  const Hand hand;
  using Synthesizer = codex::FunctionalGraspSynthesizer<Object, Hand>;
  std::optional<typename Synthesizer::Actuation> act;
  if (request.p_act) {
    typename Synthesizer::Actuation a;
    a.p_act_object = *request.p_act;
    a.d_act_object = *request.d_act;
    a.allowed_fingers.clear();
    for (const auto& name : request.fingers) {
      const auto f = Hand::finger_from_name(name);
      if (!f) throw codex::Error("the " + std::string(Hand::kName) + " hand has no finger '" + name + "'");
      a.allowed_fingers.push_back(*f);
    }
    a.exclude_from_force_closure = request.hold_without_actuation_finger;
    act = a;
  }
  Synthesizer synth(hand, object, bounds, act, request.options);
  const auto result = synth.run([](const codex::SynthesisProgress& p) {
    std::cerr << "codex-synthesize: " << p.stats.attempts << " attempts, " << p.found
              << " candidates, " << p.stats.total_time_s << " s\n";
  });
  Json list = Json::array();
  for (const auto& c : result.candidates) {
    Json j = {{"T_object_palm", codex::io::pose_json(c.T_object_palm)},
              {"q_motor_order", std::vector<double>(c.q.data(), c.q.data() + c.q.size())},
              {"actuation_finger",
               c.actuation_finger ? std::string(Hand::finger_name(*c.actuation_finger)) : "none"}};
    Json contacts = Json::array();
    for (std::size_t k = 0; k < c.contacts.size(); ++k)
      contacts.push_back(
          {{"finger", std::string(Hand::finger_name(static_cast<typename Hand::Finger>(k)))},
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
  out.json = {{"object", codex::io::sanitize_utf8(request.object_text)},
              {"hand", Hand::kName},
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
  std::string object_arg, out_path, hand_name = "leap";
  Request request;
  auto& p_act = request.p_act;
  auto& d_act = request.d_act;
  auto& options = request.options;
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
        request.fingers.clear();
        std::stringstream in(value());
        std::string f;
        while (std::getline(in, f, ',')) {
          // Both hands name their fingers alike.
          if (!codex::leap_finger_from_name(f))
            usage("unknown finger '" + f + "' (index, middle, ring, thumb)");
          request.fingers.push_back(f);
        }
        if (request.fingers.empty()) usage("--fingers needs at least one finger");
      } else if (a == "--hold-without-actuation-finger")
        request.hold_without_actuation_finger = true;
      else if (a == "--avoid-finger-collisions")
        options.problem.finger_collision = true;
      else if (a == "--hand") {
        hand_name = value();
        if (hand_name != "leap" && hand_name != "allegro")
          usage("--hand must be leap or allegro (got '" + hand_name + "')");
      }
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
  if (request.hold_without_actuation_finger && !p_act)
    usage("--hold-without-actuation-finger needs --p-act and --d-act");
  request.object_text = object_arg;
  if (!out_path.empty() && std::filesystem::is_directory(out_path))
    usage("--out '" + out_path + "' is a directory; give a file name");
  try {
    const auto colon = object_arg.find(':');
    if (colon == std::string::npos) usage("--object must be KIND:SIZES");
    const std::string kind = object_arg.substr(0, colon), spec = object_arg.substr(colon + 1);
    Outcome outcome;
    const auto synthesize = [&](const auto& object, const Eigen::AlignedBox3d& bounds) {
      return hand_name == "allegro" ? run<codex::AllegroHand>(request, object, bounds)
                                    : run<codex::LeapHand>(request, object, bounds);
    };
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
      outcome = synthesize(sdf, mesh.bounds());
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
        outcome = synthesize(
            codex::Sphere(s[0]),
            Eigen::AlignedBox3d(codex::Vector3::Constant(-s[0]), codex::Vector3::Constant(s[0])));
      } else if (kind == "box") {
        need(3);
        const codex::Vector3 h(s[0], s[1], s[2]);
        outcome = synthesize(codex::Box(h), Eigen::AlignedBox3d(-h, h));
      } else if (kind == "cylinder") {
        need(2);
        outcome = synthesize(codex::Cylinder(s[0], s[1]),
                             Eigen::AlignedBox3d(codex::Vector3(-s[0], -s[0], -s[1]),
                                                 codex::Vector3(s[0], s[0], s[1])));
      } else if (kind == "capsule") {
        need(2);
        outcome = synthesize(codex::Capsule(s[0], s[1]),
                             Eigen::AlignedBox3d(codex::Vector3(-s[0], -s[0], -s[1] - s[0]),
                                                 codex::Vector3(s[0], s[0], s[1] + s[0])));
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
