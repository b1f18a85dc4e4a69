// Loading triangle meshes from the files users have, through assimp (Debian libassimp-dev; link
// codex::assimp): OBJ (materials and texture coordinates are read and ignored), STL (ASCII and
// binary), PLY, glTF 2.0 / GLB, OFF and whatever else assimp reads. Every mesh of the file is
// taken with its node transforms applied, polygons triangulated, lines and points skipped; then
// the coordinates are scaled, turned to codex's z-up convention if the file is y-up (glTF's
// convention; give up_axis = kY), and repaired (mesh_repair.hpp: seams welded, degenerate and
// duplicate faces dropped, winding made consistent), unless repair is off.
//
// An error names the file and what is wrong: assimp's reason when it cannot read it, "no
// triangles" when it holds only lines or points.
#pragma once

#if !defined(CODEX_HAS_ASSIMP)
#error "codex/geometry/mesh_loading.hpp needs assimp: link codex::assimp (Debian package libassimp-dev)"
#endif

#include <codex/geometry/mesh_repair.hpp>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <string>

namespace codex {

struct MeshLoadOptions {
  double scale = 1.0;  // multiplies every coordinate (a file in millimetres: 0.001)
  enum class UpAxis { kZ, kY } up_axis = UpAxis::kZ;  // kY: (x, y, z) -> (x, -z, y)
  bool repair = true;
  MeshRepairOptions repair_options;
};

struct LoadedMesh {
  TriangleMesh mesh;
  MeshRepairReport repair;  // all zero when repair is off
  int source_meshes = 0;    // meshes in the file that contributed triangles
};

inline LoadedMesh load_mesh_file(const std::filesystem::path& path,
                                 const MeshLoadOptions& options = {}) {
  const std::string name = "mesh file '" + path.string() + "'";
  if (!(options.scale > 0 && std::isfinite(options.scale)))
    detail::throw_bad_argument("MeshLoadOptions::scale", detail::format_value(options.scale),
                               "must be positive and finite");
  if (!std::filesystem::exists(path)) throw Error(name + ": no such file");
  if (!std::filesystem::is_regular_file(path)) throw Error(name + ": not a regular file");
  Assimp::Importer importer;
  // Lines and points are dropped by the importer itself rather than returned as degenerate faces.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      path.string(), aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_PreTransformVertices |
                         aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  const char* const kNoTriangles =
      ": no triangles (the file holds only points or lines, or nothing)";
  if (!scene) {
    const std::string why = importer.GetErrorString();
    // What assimp says once the points and lines are removed and nothing is left.
    if (why.find("No meshes remaining") != std::string::npos) throw Error(name + kNoTriangles);
    throw Error(name + ": assimp cannot read it: " + why);
  }
  LoadedMesh out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const int base = static_cast<int>(out.mesh.vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      Vector3 x(p.x, p.y, p.z);
      if (options.up_axis == MeshLoadOptions::UpAxis::kY) x = Vector3(x.x(), -x.z(), x.y());
      x *= options.scale;
      if (!x.allFinite())
        throw Error(name + ": mesh " + std::to_string(m) + " vertex " + std::to_string(v) +
                    " is not finite");
      out.mesh.vertices.push_back(x);
    }
    int added = 0;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      out.mesh.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                      base + static_cast<int>(face.mIndices[1]),
                                      base + static_cast<int>(face.mIndices[2]));
      ++added;
    }
    out.source_meshes += added > 0;
  }
  if (out.mesh.triangles.empty())
    throw Error(name + kNoTriangles);
  out.mesh.validate(name);
  if (options.repair) {
    out.repair = repair_mesh(out.mesh, options.repair_options);
    if (out.mesh.triangles.empty())
      throw Error(name + ": every face is degenerate (" + out.repair.summary() + ")");
  }
  return out;
}

}  // namespace codex
