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
// Sizes are metres (half extents for boxes); a mesh is any file assimp reads (OBJ, STL, PLY,
// glTF/GLB, OFF, ...), scaled by SCALE (default 1), repaired, and signed by its winding number when
// it is not one closed surface; a mesh of more than 1000 triangles is solved on a 3 mm grid of its
// signed distance and every candidate checked on the exact one. With --p-act the candidates press
// the actuation point along --d-act (the inward surface normal) with one of --fingers (default
// index); with --hold-without-actuation-finger, force closure (and l*, l_bar) is taken over the
// other three fingertips. The JSON goes to stdout, or atomically to FILE with --out.
#include <codex/atomic_file.hpp>
#include <codex/io/arguments.hpp>
#include <codex/io/command_line.hpp>
#include <codex/run/synthesis_json.hpp>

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
    "       [--avoid-finger-collisions] [--synthesis-solver nlopt|codex]\n"
    "\n"
    "Functional grasp candidates for a hand on an object (Eq. 1 of CoDex), as JSON with the\n"
    "candidate fields every codex program reads (T_object_palm, q_motor_order, actuation_finger;\n"
    "codex-demo --candidates FILE takes LEAP output). Sizes in metres. A mesh is any file assimp\n"
    "reads (OBJ, STL, PLY, glTF/GLB, OFF, ...), SCALE times its coordinates; it is repaired "
    "(seams\n"
    "welded, degenerate faces dropped, faces oriented), signed by its generalized winding number\n"
    "when it is open or has several parts, and, above 1000 triangles, solved on a 3 mm grid with\n"
    "every candidate checked on the exact mesh (\"object_model\" in the JSON says what was done).\n"
    "--hand: the LEAP right hand (default) or the Allegro right hand; q_motor_order is then in "
    "the\n"
    "hand's own joint order, and the file's \"hand\" field says which.\n"
    "--avoid-finger-collisions: no two fingers' capsules may overlap (off by default).\n"
    "--synthesis-solver: nlopt (NLopt's SLSQP, default) or codex (codex's SQP with step\n"
    "regularisation on l* smoothed by 3e-3: about 4x faster per candidate, more restarts\n"
    "feasible, l_bar close to NLopt's: benchmarks/README.md; l* and l_bar are exact either way).\n"
    "Exit status: 0 with at least one candidate, 3 when none was found (the JSON says why),\n"
    "1 on bad input, 2 on bad arguments.\n";

[[noreturn]] void usage(const std::string& message) {
  codex::io::exit_with_usage("codex-synthesize", message, kUsage);
}

// The command line, checked (a bad argument exits 2 with the usage).
struct Arguments {
  std::string object, out;  // --object's text; --out's file (empty: standard output)
  codex::run::SynthesisRequest request;
  codex::ObjectSpec spec;  // --object, parsed
};

Arguments parse_arguments(int argc, char** argv) {
  Arguments a;
  std::string& object_arg = a.object;
  std::string& out_path = a.out;
  codex::run::SynthesisRequest& request = a.request;
  auto& p_act = request.p_act;
  auto& d_act = request.d_act;
  auto& options = request.options;
  std::string fingers;
  std::optional<std::vector<double>> p_act_arg, d_act_arg;
  bool hold = false, avoid = false;
  codex::io::CommandLine cli;
  cli.text("--object", object_arg)
      .numbers("--p-act", p_act_arg, 3)
      .numbers("--d-act", d_act_arg, 3)
      .text("--fingers", fingers)
      .flag("--hold-without-actuation-finger", hold)
      .flag("--avoid-finger-collisions", avoid)
      .custom("--synthesis-solver",
              [&](const std::string& v) {
                codex::use_synthesis_solver(options, codex::parse_synthesis_solver(v));
              })
      .custom("--hand",
              [&](const std::string& v) {
                if (!codex::KnownHands::contains(v))
                  throw codex::Error("--hand must be one of " + codex::KnownHands::names() +
                                     " (got '" + v + "')");
                request.hand = v;
              })
      .integer("--count", options.candidates_wanted, 1, 10000)
      .integer("--seed", options.seed, 0, std::numeric_limits<long long>::max())
      .integer("--threads", options.num_threads, 0, 1024)
      .number("--table-height", options.problem.table_height_m, -10, 10)
      .text("--out", out_path);
  codex::io::parse_or_exit(cli, argc, argv, "codex-synthesize", kUsage);
  const auto vector3 = [](const std::vector<double>& v) {
    return codex::Vector3(v[0], v[1], v[2]);
  };
  if (p_act_arg) p_act = vector3(*p_act_arg);
  if (d_act_arg) d_act = vector3(*d_act_arg);
  if (hold) request.hold_without_actuation_finger = true;
  if (avoid) options.problem.finger_collision = true;
  if (cli.given("--fingers")) {
    request.fingers.clear();
    std::stringstream in(fingers);
    std::string f;
    while (std::getline(in, f, ',')) request.fingers.push_back(f);
    if (request.fingers.empty()) usage("--fingers needs at least one finger");
  }
  if (object_arg.empty()) usage("--object is required");
  if (p_act.has_value() != d_act.has_value()) usage("--p-act and --d-act go together");
  if (request.hold_without_actuation_finger && !p_act)
    usage("--hold-without-actuation-finger needs --p-act and --d-act");
  try {
    codex::run::validate_synthesis_request(request);  // the fingers' names, for the named hand
  } catch (const codex::Error& e) {
    usage(std::string(codex::message_for_program(e)));
  }
  if (!out_path.empty() && std::filesystem::is_directory(out_path))
    usage("--out '" + out_path + "' is a directory; give a file name");
  codex::ObjectSpec spec;
  try {
    spec = codex::parse_object_spec(object_arg);
  } catch (const codex::Error& e) {
    usage(std::string(codex::message_for_program(e)));
  }
  a.spec = spec;
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const Arguments args = parse_arguments(argc, argv);
  const codex::ObjectSpec& spec = args.spec;
  const codex::run::SynthesisRequest& request = args.request;
  const std::string& out_path = args.out;
  try {
    const Json json =
        codex::run::synthesize_json(spec, request, [](const codex::SynthesisProgress& p) {
          std::cerr << "codex-synthesize: " << p.stats.attempts << " attempts, " << p.found
                    << " candidates, " << p.stats.total_time_s << " s\n";
        });
    const std::string text = json.dump(2) + "\n";
    if (out_path.empty())
      std::cout << text;
    else
      codex::write_file_atomically(out_path, text);
    if (json["candidates"].empty()) {
      std::cerr << "codex-synthesize: no candidate found: " << json["reason"].get<std::string>()
                << "\n";
      return 3;
    }
  } catch (const codex::Error& e) {
    std::cerr << "codex-synthesize: " << codex::message_for_program(e) << "\n";
    return 1;
  }
  return 0;
}
