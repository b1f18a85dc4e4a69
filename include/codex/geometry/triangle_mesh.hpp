// An indexed triangle mesh: vertices and counter-clockwise (seen from outside) triangles. Files are
// read by mesh_loading.hpp (assimp: OBJ, STL, PLY, glTF/GLB, OFF, ...), repaired by
// mesh_repair.hpp and signed by mesh_sdf.hpp.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <string>
#include <vector>

namespace codex {

struct TriangleMesh {
  std::vector<Vector3> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside

  // Axis-aligned bounds.
  Eigen::AlignedBox3d bounds() const {
    Eigen::AlignedBox3d b;
    for (const auto& v : vertices) b.extend(v);
    return b;
  }
  void validate(const std::string& source) const {
    for (std::size_t t = 0; t < triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        if (triangles[t](k) < 0 || triangles[t](k) >= static_cast<int>(vertices.size()))
          throw Error(source + ": triangle " + std::to_string(t) + " refers to vertex " +
                      std::to_string(triangles[t](k)) + " of " + std::to_string(vertices.size()));
    for (std::size_t i = 0; i < vertices.size(); ++i)
      if (!vertices[i].allFinite())
        throw Error(source + ": vertex " + std::to_string(i) + " is not finite");
  }
};

}  // namespace codex
