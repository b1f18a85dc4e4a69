// codex.synthesize: functional grasp synthesis (Eq. 1) on a primitive, a mesh file or vertex/face
// arrays, returning what codex-synthesize writes (codex/run/synthesis_json.hpp), as Python objects.
// The GIL is released while the restarts run on all cores; Ctrl-C stops after the current batch of
// restarts and raises KeyboardInterrupt.
#include "arrays.hpp"
#include "solver_argument.hpp"

#include <codex/run/synthesis_json.hpp>

#include <pybind11/stl.h>

#include <atomic>
#include <filesystem>

namespace codex::python {
namespace {

// nlohmann::json -> Python, through the json module (exact for the numbers codex writes).
py::object to_python(const run::Json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

run::SynthesisRequest request_from(int count, long long seed, int threads, const py::object& actuation,
                                  const std::string& hand, const py::object& table_height,
                                  bool avoid_finger_collisions, int max_attempts,
                                  double time_budget_s, const std::string& solver) {
  run::SynthesisRequest r;
  r.hand = hand;
  if (count < 1) throw py::value_error("count must be >= 1 (got " + std::to_string(count) + ")");
  if (seed < 0) throw py::value_error("seed must be >= 0");
  if (threads < 0) throw py::value_error("threads must be >= 0 (0 = every core)");
  if (max_attempts < 1) throw py::value_error("max_attempts must be >= 1");
  if (!(time_budget_s > 0)) throw py::value_error("time_budget_s must be positive");
  r.options.candidates_wanted = count;
  r.options.seed = static_cast<std::uint64_t>(seed);
  r.options.num_threads = threads;
  r.options.max_attempts = max_attempts;
  r.options.time_budget_s = time_budget_s;
  r.options.problem.finger_collision = avoid_finger_collisions;
  use_synthesis_solver(r.options, synthesis_solver_argument(solver, "solver"));
  if (!table_height.is_none()) {
    const double z = table_height.cast<double>();
    if (!std::isfinite(z)) throw py::value_error("table_height must be finite");
    r.options.problem.table_height_m = z;
  }
  if (!actuation.is_none()) {
    if (!py::isinstance<py::dict>(actuation))
      throw py::value_error(
          "actuation must be a dict: {'p_act': (3,), 'd_act': (3,), 'fingers': ['index'], "
          "'hold_without_actuation_finger': False}");
    const auto d = actuation.cast<py::dict>();
    for (const auto& item : d) {
      const auto key = item.first.cast<std::string>();
      if (key != "p_act" && key != "d_act" && key != "fingers" &&
          key != "hold_without_actuation_finger")
        throw py::value_error("actuation: unknown key '" + key +
                              "' (p_act, d_act, fingers, hold_without_actuation_finger)");
    }
    if (!d.contains("p_act") || !d.contains("d_act"))
      throw py::value_error("actuation needs both 'p_act' and 'd_act'");
    r.p_act = vector3(d["p_act"], "actuation['p_act']");
    r.d_act = vector3(d["d_act"], "actuation['d_act']");
    if (d.contains("fingers")) {
      const py::object f = d["fingers"];
      r.fingers = py::isinstance<py::str>(f) ? std::vector<std::string>{f.cast<std::string>()}
                                             : f.cast<std::vector<std::string>>();
    }
    if (d.contains("hold_without_actuation_finger"))
      r.hold_without_actuation_finger = d["hold_without_actuation_finger"].cast<bool>();
  }
  run::validate_synthesis_request(r);
  return r;
}

TriangleMesh mesh_from_arrays(const py::handle& vertices, const py::handle& faces) {
  const DoubleArray v = real_array(vertices, "vertices", {-1, 3}, "(V, 3)");
  const py::array f_any = py::array::ensure(faces);
  if (!f_any || (f_any.dtype().kind() != 'i' && f_any.dtype().kind() != 'u'))
    throw py::value_error("faces must be an integer array of shape (F, 3)");
  const auto f = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(f_any);
  if (!f || f.ndim() != 2 || f.shape(1) != 3)
    throw py::value_error("faces must have shape (F, 3), got " + shape_text(f_any));
  TriangleMesh mesh;
  const auto vv = v.unchecked<2>();
  for (py::ssize_t i = 0; i < v.shape(0); ++i) mesh.vertices.emplace_back(vv(i, 0), vv(i, 1), vv(i, 2));
  const auto ff = f.unchecked<2>();
  for (py::ssize_t i = 0; i < f.shape(0); ++i) {
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      const long long idx = ff(i, k);
      if (idx < 0 || idx >= v.shape(0))
        throw py::value_error("faces[" + std::to_string(i) + "] refers to vertex " +
                              std::to_string(idx) + " of " + std::to_string(v.shape(0)));
      t(k) = static_cast<int>(idx);
    }
    mesh.triangles.push_back(t);
  }
  if (mesh.triangles.empty()) throw py::value_error("faces is empty");
  return mesh;
}

py::object synthesize(const py::object& object, int count, long long seed, int threads,
                      const py::object& actuation, const std::string& hand,
                      const py::object& table_height, bool avoid_finger_collisions,
                      int max_attempts, double time_budget_s, double scale,
                      const std::string& solver) {
  const run::SynthesisRequest request =
      request_from(count, seed, threads, actuation, hand, table_height, avoid_finger_collisions,
                   max_attempts, time_budget_s, solver);
  if (!(scale > 0 && std::isfinite(scale))) throw py::value_error("scale must be positive");

  // Ctrl-C: checked (with the GIL) after each batch of restarts.
  std::atomic<bool> interrupted{false};
  const auto check_signals = [&interrupted](const SynthesisProgress&) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) interrupted = true;
    return interrupted.load();
  };
  run::Json json;
  const auto finish = [&]() -> py::object {
    if (interrupted) throw py::error_already_set();
    return to_python(json);
  };

  if (py::isinstance<py::tuple>(object) || py::isinstance<py::list>(object)) {
    const auto parts = object.cast<py::sequence>();
    if (parts.size() != 2)
      throw py::value_error("object as arrays must be (vertices (V, 3), faces (F, 3))");
    TriangleMesh mesh = mesh_from_arrays(parts[0], parts[1]);
    for (auto& v : mesh.vertices) v *= scale;
    const std::string text = "arrays:" + std::to_string(mesh.vertices.size()) + " vertices," +
                             std::to_string(mesh.triangles.size()) + " faces";
    py::gil_scoped_release release;
    MeshObjectOptions options = request.mesh;
    if (options.threads == 0) options.threads = request.options.num_threads;
    const MeshObject prepared(std::move(mesh), "object (vertex and face arrays)", options);
    json = run::synthesize_json(prepared, request, text, check_signals);
  } else {
    std::string text;
    if (py::isinstance<py::str>(object)) {
      text = object.cast<std::string>();
    } else if (py::hasattr(object, "__fspath__")) {
      text = "mesh:" + py::str(object.attr("__fspath__")()).cast<std::string>();
    } else {
      throw py::value_error(
          "object must be 'sphere:R', 'box:HX,HY,HZ', 'cylinder:R,HH', 'capsule:R,HL', "
          "'mesh:PATH[,SCALE]', a path to a mesh file, or (vertices, faces) arrays");
    }
    // A bare path to a file is a mesh.
    if (text.find(':') == std::string::npos && std::filesystem::is_regular_file(text))
      text = "mesh:" + text;
    ObjectSpec spec = parse_object_spec(text);
    if (spec.kind == ObjectSpec::Kind::kMesh) spec.mesh_scale *= scale;
    else if (scale != 1.0)
      throw py::value_error("scale applies to meshes only; give a primitive's sizes in metres");
    py::gil_scoped_release release;
    json = run::synthesize_json(spec, request, check_signals);
  }
  return finish();
}

}  // namespace

void bind_synthesis(py::module_& m) {
  using namespace pybind11::literals;
  m.def("synthesize", &synthesize, "object"_a, "count"_a = 5, "seed"_a = 0, "threads"_a = 0,
        "actuation"_a = py::none(), "hand"_a = "leap", "table_height"_a = py::none(),
        "avoid_finger_collisions"_a = false, "max_attempts"_a = 400, "time_budget_s"_a = 20.0,
        "scale"_a = 1.0, "solver"_a = "nlopt",
        R"(Functional grasp candidates (Eq. 1 of CoDex) for the LEAP or Allegro right hand.

object: 'sphere:R', 'box:HX,HY,HZ' (half extents), 'cylinder:R,HALF_HEIGHT',
'capsule:R,HALF_LENGTH' (metres, along z), 'mesh:PATH[,SCALE]' or a path (any file assimp reads:
OBJ, STL, PLY, glTF/GLB, OFF, ...), or a (vertices (V, 3), faces (F, 3)) pair of arrays; `scale`
multiplies a mesh's coordinates. A mesh is repaired (seams welded, degenerate faces dropped, faces
oriented), signed by its generalized winding number when it is open or has several parts, and
above 1000 triangles solved on a 3 mm grid with every candidate checked on the exact mesh; the
result's 'object_model' says what was done. actuation: {'p_act': (3,), 'd_act': (3,) inward normal,
'fingers': ['index', ...], 'hold_without_actuation_finger': False}: candidates press p_act along
d_act with one of the fingers. table_height: the table plane z in the object frame.
solver: 'nlopt' (NLopt's SLSQP, the default) or 'codex' (codex's SQP with step regularisation on
l* smoothed by 3e-3: about 4x faster per candidate, more restarts feasible, l_bar close to NLopt's;
benchmarks/README.md). The candidates' l* and l_bar are the exact LP's either way.
Returns the dict codex-synthesize writes: 'candidates' (best l_bar first, each with
'T_object_palm' {'position', 'quaternion_wxyz'}, 'q_motor_order', 'actuation_finger',
'contacts', 'l_star', 'l_bar', 'worst_constraint', 'solve_time_s', 'attempt'), 'stats', 'reason',
'object', 'hand', 'synthesis' (the solver used). For a given seed and thread count the result is deterministic.)");
}

}  // namespace codex::python
