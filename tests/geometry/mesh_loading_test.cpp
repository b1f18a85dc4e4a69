// load_mesh_file through assimp: one closed object written as a textured OBJ with seam-duplicated
// vertices, binary and ASCII STL, PLY and GLB loads to the same signed-distance field; scale and
// up-axis options; clear errors for files that cannot be used.
#include <codex/geometry/mesh_loading.hpp>
#include <codex/geometry/mesh_sdf.hpp>

#include <assimp/Exporter.hpp>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

namespace {

using codex::TriangleMesh;
using codex::Vector3;

// A UV sphere as exporters write it: the seam column (longitude 0 = 2 pi) and each pole are
// duplicated per longitude, so the raw mesh is open along the seam and degenerate at the poles.
TriangleMesh uv_sphere(double r, int rings, int segments) {
  TriangleMesh m;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j <= segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      m.vertices.emplace_back(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph),
                              r * std::cos(th));
    }
  const auto id = [&](int i, int j) { return i * (segments + 1) + j; };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      // Counter-clockwise from outside (theta grows downwards from the north pole).
      m.triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

std::unique_ptr<aiScene> scene_of(const TriangleMesh& m) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode();
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned[1]{0};
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh*[1]{new aiMesh()};
  aiMesh* mesh = scene->mMeshes[0];
  mesh->mMaterialIndex = 0;
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mNumVertices = static_cast<unsigned>(m.vertices.size());
  mesh->mVertices = new aiVector3D[mesh->mNumVertices];
  mesh->mTextureCoords[0] = new aiVector3D[mesh->mNumVertices];  // texture coordinates, as a
  mesh->mNumUVComponents[0] = 2;                                  // textured export has
  for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
    const Vector3& p = m.vertices[v];
    mesh->mVertices[v] = aiVector3D(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                    static_cast<float>(p.z()));
    mesh->mTextureCoords[0][v] = aiVector3D(static_cast<float>(v % 7) / 7.0f, 0.5f, 0.0f);
  }
  mesh->mNumFaces = static_cast<unsigned>(m.triangles.size());
  mesh->mFaces = new aiFace[mesh->mNumFaces];
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    mesh->mFaces[f].mNumIndices = 3;
    mesh->mFaces[f].mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k)
      mesh->mFaces[f].mIndices[k] = static_cast<unsigned>(m.triangles[f](k));
  }
  return scene;
}

class MeshLoading : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() /
           ("codex_mesh_loading_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    const auto scene = scene_of(uv_sphere(kRadius, 12, 24));
    Assimp::Exporter exporter;
    for (const auto& [format, file] : kFiles)
      ASSERT_EQ(exporter.Export(scene.get(), format, (dir_ / file).string()), AI_SUCCESS)
          << format << ": " << exporter.GetErrorString();
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static constexpr double kRadius = 0.04;
  static inline const std::vector<std::pair<const char*, const char*>> kFiles = {
      {"obj", "sphere.obj"}, {"stlb", "sphere_binary.stl"}, {"stl", "sphere_ascii.stl"},
      {"plyb", "sphere.ply"}, {"glb2", "sphere.glb"}};
  static inline std::filesystem::path dir_;
};

TEST_F(MeshLoading, EveryFormatGivesTheSameClosedSdf) {
  TriangleMesh reference = uv_sphere(kRadius, 12, 24);
  codex::repair_mesh(reference);
  const codex::MeshSdf expected(reference, "reference");
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> u(-2 * kRadius, 2 * kRadius);
  std::vector<Vector3> probes;
  for (int k = 0; k < 300; ++k) probes.emplace_back(u(gen), u(gen), u(gen));
  for (const auto& [format, file] : kFiles) {
    const auto loaded = codex::load_mesh_file(dir_ / file);
    EXPECT_TRUE(loaded.repair.closed) << file << ": " << loaded.repair.summary();
    EXPECT_EQ(loaded.mesh.vertices.size(), reference.vertices.size()) << file;
    EXPECT_EQ(loaded.mesh.triangles.size(), reference.triangles.size()) << file;
    const codex::MeshSdf sdf(loaded.mesh, file);
    for (const Vector3& p : probes) {
      EXPECT_NEAR(sdf.distance(p), expected.distance(p), 2e-6) << file;  // float32 files
      // and the sphere itself, to the tessellation's chord error
      EXPECT_NEAR(sdf.distance(p), p.norm() - kRadius, 1.5e-3) << file;
    }
  }
}

TEST_F(MeshLoading, ScaleAndUpAxis) {
  codex::MeshLoadOptions o;
  o.scale = 2.0;
  o.up_axis = codex::MeshLoadOptions::UpAxis::kY;
  const auto plain = codex::load_mesh_file(dir_ / "sphere.ply");
  const auto moved = codex::load_mesh_file(dir_ / "sphere.ply", o);
  ASSERT_EQ(plain.mesh.vertices.size(), moved.mesh.vertices.size());
  for (std::size_t i = 0; i < plain.mesh.vertices.size(); ++i) {
    const Vector3& a = plain.mesh.vertices[i];
    EXPECT_NEAR((moved.mesh.vertices[i] - 2.0 * Vector3(a.x(), -a.z(), a.y())).norm(), 0, 1e-12);
  }
  // Turning the axes is a rotation: the result is still closed and outward.
  EXPECT_TRUE(moved.repair.closed);
}

TEST_F(MeshLoading, WithoutRepairTheSeamsStayOpen) {
  codex::MeshLoadOptions o;
  o.repair = false;
  const auto raw = codex::load_mesh_file(dir_ / "sphere_binary.stl", o);
  EXPECT_THROW(codex::MeshSdf(raw.mesh, "raw"), codex::Error);
}

TEST_F(MeshLoading, ErrorsNameTheFileAndTheReason) {
  const auto expect_error = [](const std::filesystem::path& p, const std::string& part) {
    try {
      codex::load_mesh_file(p);
      ADD_FAILURE() << p << " loaded";
    } catch (const codex::Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(p.string()), std::string::npos) << what;
      EXPECT_NE(what.find(part), std::string::npos) << what;
    }
  };
  expect_error(dir_ / "missing.obj", "no such file");
  expect_error(dir_, "not a regular file");
  {
    std::ofstream(dir_ / "garbage.glb") << "this is not a glTF file";
  }
  expect_error(dir_ / "garbage.glb", "assimp cannot read it");
  {
    std::ofstream(dir_ / "lines.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n";
  }
  expect_error(dir_ / "lines.obj", "no triangles");
  codex::MeshLoadOptions bad;
  bad.scale = -1;
  EXPECT_THROW(codex::load_mesh_file(dir_ / "sphere.ply", bad), codex::Error);
}

}  // namespace
