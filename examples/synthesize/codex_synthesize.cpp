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
#include <codex/geometry/mesh_sdf.hpp>
#include <codex/synthesis/synthesizer.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace {

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "codex-synthesize: " << message
            << "\n"
               "usage: codex-synthesize --object "
               "sphere:R|box:HX,HY,HZ|cylinder:R,HH|capsule:R,HL|mesh:PATH[,SCALE]\n"
               "       [--p-act X,Y,Z --d-act X,Y,Z [--fingers index,middle,ring,thumb]\n"
               "        [--hold-without-actuation-finger]] [--count N] [--seed S]\n"
               "       [--threads T] [--table-height Z] [--out FILE]\n";
  std::exit(2);
}

std::vector<double> numbers(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    double v = 0;
    if (!codex::detail::parse_number(item, v))
      usage(what + ": '" + item + "' is not a finite number");
    out.push_back(v);
  }
  return out;
}

codex::Vector3 vector3(const std::string& text, const std::string& what) {
  const auto v = numbers(text, what);
  if (v.size() != 3) usage(what + " needs three comma-separated numbers");
  return {v[0], v[1], v[2]};
}

std::string json(const codex::Vector3& v) {
  std::ostringstream o;
  o.precision(10);
  o << '[' << v.x() << ", " << v.y() << ", " << v.z() << ']';
  return o.str();
}

const char* finger_name(codex::LeapFinger f) {
  static const char* names[] = {"index", "middle", "ring", "thumb"};
  return names[static_cast<int>(f)];
}

template <typename Object>
std::string run(const Object& object, const Eigen::AlignedBox3d& bounds,
                const std::optional<codex::ActuationSpec>& act,
                const codex::SynthesisOptions& options, const std::string& object_text) {
  const codex::LeapHand hand;
  codex::FunctionalGraspSynthesizer<Object> synth(hand, object, bounds, act, options);
  const auto result = synth.run([](const codex::SynthesisStats& s, int found) {
    std::cerr << "codex-synthesize: " << s.attempts << " attempts, " << found << " candidates, "
              << s.total_time_s << " s\n";
  });
  std::ostringstream o;
  o.precision(10);
  o << "{\n  \"object\": \"" << object_text << "\",\n  \"candidates\": [";
  for (std::size_t i = 0; i < result.candidates.size(); ++i) {
    const auto& c = result.candidates[i];
    const Eigen::Quaterniond q(c.T_object_palm.linear());
    o << (i ? "," : "") << "\n    {\"palm_position\": " << json(c.T_object_palm.translation())
      << ", \"palm_quaternion_wxyz\": [" << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z()
      << "],\n     \"joints_motor_order\": [";
    for (int j = 0; j < 16; ++j) o << (j ? ", " : "") << c.q(j);
    o << "],\n     \"contacts\": [";
    for (std::size_t k = 0; k < c.contacts.size(); ++k)
      o << (k ? ", " : "") << "{\"finger\": \"" << finger_name(static_cast<codex::LeapFinger>(k))
        << "\", \"p\": " << json(c.contacts[k].p_object)
        << ", \"n\": " << json(c.contacts[k].n_object) << "}";
    o << "],\n     \"l_star\": " << c.l_star << ", \"l_bar\": " << c.l_bar
      << ", \"actuation_finger\": "
      << (c.actuation_finger ? std::string("\"") + finger_name(*c.actuation_finger) + "\""
                             : std::string("null"))
      << ", \"worst_constraint\": " << c.constraints.worst()
      << ", \"solve_time_s\": " << c.solve_time_s << ", \"attempt\": " << c.attempt << "}";
  }
  o << "\n  ],\n  \"stats\": {\"attempts\": " << result.stats.attempts
    << ", \"solver_converged\": " << result.stats.solver_converged
    << ", \"feasible\": " << result.stats.feasible
    << ", \"duplicates\": " << result.stats.duplicates
    << ", \"total_time_s\": " << result.stats.total_time_s << "},\n  \"reason\": \""
    << result.reason << "\"\n}\n";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::string object_arg, out_path;
  std::optional<codex::Vector3> p_act, d_act;
  std::vector<codex::LeapFinger> fingers = {codex::LeapFinger::kIndex};
  bool hold_without_actuation_finger = false;
  codex::SynthesisOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--object")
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
        if (f == "index")
          fingers.push_back(codex::LeapFinger::kIndex);
        else if (f == "middle")
          fingers.push_back(codex::LeapFinger::kMiddle);
        else if (f == "ring")
          fingers.push_back(codex::LeapFinger::kRing);
        else if (f == "thumb")
          fingers.push_back(codex::LeapFinger::kThumb);
        else
          usage("unknown finger '" + f + "' (index, middle, ring, thumb)");
      }
    } else if (a == "--hold-without-actuation-finger")
      hold_without_actuation_finger = true;
    else if (a == "--count")
      options.candidates_wanted = static_cast<int>(numbers(value(), "--count").at(0));
    else if (a == "--seed")
      options.seed = static_cast<std::uint64_t>(numbers(value(), "--seed").at(0));
    else if (a == "--threads")
      options.num_threads = static_cast<int>(numbers(value(), "--threads").at(0));
    else if (a == "--table-height")
      options.problem.table_height_m = numbers(value(), "--table-height").at(0);
    else if (a == "--out")
      out_path = value();
    else
      usage("unknown argument '" + a + "'");
  }
  if (object_arg.empty()) usage("--object is required");
  if (p_act.has_value() != d_act.has_value()) usage("--p-act and --d-act go together");
  std::optional<codex::ActuationSpec> act;
  if (hold_without_actuation_finger && !p_act)
    usage("--hold-without-actuation-finger needs --p-act and --d-act");
  if (p_act) act = codex::ActuationSpec{*p_act, *d_act, fingers, hold_without_actuation_finger};
  try {
    const auto colon = object_arg.find(':');
    if (colon == std::string::npos) usage("--object must be KIND:SIZES");
    const std::string kind = object_arg.substr(0, colon), spec = object_arg.substr(colon + 1);
    std::string text;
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
      text = run(sdf, mesh.bounds(), act, options, object_arg);
    } else {
      const auto s = numbers(spec, "--object " + kind);
      const auto need = [&](std::size_t n) {
        if (s.size() != n) usage("--object " + kind + " needs " + std::to_string(n) + " sizes");
      };
      if (kind == "sphere") {
        need(1);
        text = run(
            codex::Sphere(s[0]),
            Eigen::AlignedBox3d(codex::Vector3::Constant(-s[0]), codex::Vector3::Constant(s[0])),
            act, options, object_arg);
      } else if (kind == "box") {
        need(3);
        const codex::Vector3 h(s[0], s[1], s[2]);
        text = run(codex::Box(h), Eigen::AlignedBox3d(-h, h), act, options, object_arg);
      } else if (kind == "cylinder") {
        need(2);
        text = run(codex::Cylinder(s[0], s[1]),
                   Eigen::AlignedBox3d(codex::Vector3(-s[0], -s[0], -s[1]),
                                       codex::Vector3(s[0], s[0], s[1])),
                   act, options, object_arg);
      } else if (kind == "capsule") {
        need(2);
        text = run(codex::Capsule(s[0], s[1]),
                   Eigen::AlignedBox3d(codex::Vector3(-s[0], -s[0], -s[1] - s[0]),
                                       codex::Vector3(s[0], s[0], s[1] + s[0])),
                   act, options, object_arg);
      } else {
        usage("unknown object kind '" + kind + "'");
      }
    }
    if (out_path.empty()) {
      std::cout << text;
    } else {
      const std::string tmp = out_path + ".tmp";
      {
        std::ofstream f(tmp, std::ios::trunc);
        f << text;
        if (!f) throw codex::Error("cannot write '" + tmp + "'");
      }
      std::filesystem::rename(tmp, out_path);
    }
  } catch (const codex::Error& e) {
    std::cerr << "codex-synthesize: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
