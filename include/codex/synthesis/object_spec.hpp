// An object to synthesise grasps on, written as one line of text: what codex-synthesize's --object
// and the Python codex.synthesize() accept.
//
//   sphere:R | box:HX,HY,HZ | cylinder:R,HALF_HEIGHT | capsule:R,HALF_LENGTH | mesh:PATH[,SCALE]
//
// Sizes are metres (half extents for boxes; cylinders and capsules along z); a mesh is any file
// assimp reads (OBJ, STL, PLY, glTF/GLB, OFF, ...: mesh_loading.hpp, which needs codex::assimp)
// whose coordinates are multiplied by SCALE (default 1). parse_object_spec() checks the form only
// (a kind it knows, the right number of finite numbers); visit_object() builds the signed-distance
// field, which checks the values (a negative radius) and loads, repairs and signs the mesh
// (mesh_object.hpp), and calls the visitor with the field, its bounding box and the exact field to
// check candidates on (nullptr unless the field is a grid of a large mesh). The two steps are
// apart so that a program can tell a malformed request (a usage error) from an object that cannot
// be used.
#pragma once

#include <codex/geometry/mesh_object.hpp>
#include <codex/geometry/signed_distance.hpp>
#if defined(CODEX_HAS_ASSIMP)
#include <codex/geometry/mesh_loading.hpp>
#endif

#include <charconv>
#include <string>
#include <vector>

namespace codex {

namespace detail {
inline bool parse_finite_number(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(out);
}
}  // namespace detail

struct ObjectSpec {
  enum class Kind { kSphere, kBox, kCylinder, kCapsule, kMesh };
  Kind kind = Kind::kSphere;
  std::vector<double> sizes;  // the numbers after the colon (primitives)
  std::string mesh_path;      // kMesh
  double mesh_scale = 1.0;    // kMesh
  std::string text;           // as given
};

// Throws codex::Error naming what is wrong with the text's form.
inline ObjectSpec parse_object_spec(const std::string& text) {
  ObjectSpec spec;
  spec.text = text;
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw Error("object '" + text +
                "' must be KIND:SIZES (sphere:R, box:HX,HY,HZ, cylinder:R,HH, capsule:R,HL or "
                "mesh:PATH[,SCALE])");
  const std::string kind = text.substr(0, colon), rest = text.substr(colon + 1);
  if (kind == "mesh") {
    spec.kind = ObjectSpec::Kind::kMesh;
    spec.mesh_path = rest;
    const auto comma = rest.rfind(',');
    double scale = 1.0;
    if (comma != std::string::npos && detail::parse_finite_number(rest.substr(comma + 1), scale)) {
      spec.mesh_path = rest.substr(0, comma);
      if (!(scale > 0 && std::isfinite(scale)))
        throw Error("object '" + text + "': the mesh scale must be a positive number");
      spec.mesh_scale = scale;
    }
    if (spec.mesh_path.empty()) throw Error("object '" + text + "': mesh: needs a file name");
    return spec;
  }
  std::size_t wanted = 0;
  if (kind == "sphere") {
    spec.kind = ObjectSpec::Kind::kSphere;
    wanted = 1;
  } else if (kind == "box") {
    spec.kind = ObjectSpec::Kind::kBox;
    wanted = 3;
  } else if (kind == "cylinder") {
    spec.kind = ObjectSpec::Kind::kCylinder;
    wanted = 2;
  } else if (kind == "capsule") {
    spec.kind = ObjectSpec::Kind::kCapsule;
    wanted = 2;
  } else {
    throw Error("object '" + text + "': unknown object kind '" + kind +
                "' (sphere, box, cylinder, capsule or mesh)");
  }
  std::size_t begin = 0;
  while (true) {
    const auto comma = rest.find(',', begin);
    const std::string item = rest.substr(begin, comma == std::string::npos ? comma : comma - begin);
    double v = 0;
    if (!detail::parse_finite_number(item, v) || !std::isfinite(v))
      throw Error("object '" + text + "': '" + item + "' is not a finite number");
    spec.sizes.push_back(v);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (spec.sizes.size() != wanted)
    throw Error("object '" + text + "': " + kind + " needs " + std::to_string(wanted) +
                (wanted == 1 ? " size" : " sizes") + ", got " + std::to_string(spec.sizes.size()));
  return spec;
}

// What visit_object built, for reports: the kind, and for a mesh its size, repair, sign method
// and grid.
struct ObjectModel {
  std::string kind;  // sphere, box, cylinder, capsule or mesh
  int triangles = 0;
  MeshRepairReport repair;
  MeshSdfInfo sdf;
  double grid_spacing_m = 0;  // 0: the solver uses the exact field
};

inline ObjectModel describe(const MeshObject& object) {
  ObjectModel m;
  m.kind = "mesh";
  m.triangles = object.triangles();
  m.repair = object.repair();
  m.sdf = object.exact().info();
  m.grid_spacing_m = object.grid() ? object.grid()->spacing() : 0.0;
  return m;
}

// visitor(const auto& field, const Eigen::AlignedBox3d& bounds, const MeshSdf* exact); returns
// what the visitor returns. `model`, if given, is filled before the visitor is called.
template <typename Visitor>
decltype(auto) visit_object(const ObjectSpec& spec, Visitor&& visitor,
                            const MeshObjectOptions& mesh_options = {},
                            ObjectModel* model = nullptr) {
  const auto& s = spec.sizes;
  const MeshSdf* none = nullptr;
  const auto primitive = [&](const char* kind) {
    if (model) *model = ObjectModel{kind, 0, {}, {}, 0.0};
  };
  switch (spec.kind) {
    case ObjectSpec::Kind::kSphere:
      primitive("sphere");
      return visitor(Sphere(s[0]),
                     Eigen::AlignedBox3d(Vector3::Constant(-s[0]), Vector3::Constant(s[0])), none);
    case ObjectSpec::Kind::kBox: {
      primitive("box");
      const Vector3 h(s[0], s[1], s[2]);
      return visitor(Box(h), Eigen::AlignedBox3d(-h, h), none);
    }
    case ObjectSpec::Kind::kCylinder:
      primitive("cylinder");
      return visitor(Cylinder(s[0], s[1]),
                     Eigen::AlignedBox3d(Vector3(-s[0], -s[0], -s[1]), Vector3(s[0], s[0], s[1])),
                     none);
    case ObjectSpec::Kind::kCapsule:
      primitive("capsule");
      return visitor(Capsule(s[0], s[1]),
                     Eigen::AlignedBox3d(Vector3(-s[0], -s[0], -s[1] - s[0]),
                                         Vector3(s[0], s[0], s[1] + s[0])),
                     none);
    case ObjectSpec::Kind::kMesh: {
#if defined(CODEX_HAS_ASSIMP)
      MeshLoadOptions load;
      load.scale = spec.mesh_scale;
      load.repair = false;  // MeshObject repairs
      const MeshObject object(load_mesh_file(spec.mesh_path, load).mesh, spec.mesh_path,
                              mesh_options);
      if (model) *model = describe(object);
      return object.visit(visitor);
#else
      (void)mesh_options;
      throw Error("object '" + spec.text +
                  "': mesh files are read through assimp, and this program was built without it "
                  "(install libassimp-dev and link codex::assimp)");
#endif
    }
  }
  throw Error("visit_object: unknown object kind");
}

}  // namespace codex
