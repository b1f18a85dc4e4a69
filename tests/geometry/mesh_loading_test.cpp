// load_mesh_file through assimp: one closed object written as a textured OBJ with seam-duplicated
// vertices, binary and ASCII STL, PLY and GLB loads to the same signed-distance field; scale and
// up-axis options; clear errors for files that cannot be used.
#include <codex/geometry/mesh_loading.hpp>
#include <codex/geometry/mesh_sdf.hpp>
#if defined(CODEX_TEST_SYNTHESIS_JSON)
#include <codex/run/synthesis_json.hpp>
#endif

#include <assimp/Exporter.hpp>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "../support/meshes.hpp"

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
  EXPECT_THROW(codex::MeshSdf(raw.mesh, "raw", codex::MeshSign::kPseudonormal), codex::Error);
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

// The formats the hand-written readers used to parse (they are gone: assimp reads them): an indexed
// OBJ and ASCII and binary STL soups of one box load to the box, welded and closed.
TEST_F(MeshLoading, ObjAndBothStlFormsGiveTheBox) {
  const TriangleMesh box = codex::testing::box_mesh(Vector3(0.05, 0.03, 0.02), 3);
  const codex::MeshSdf expected(box, "box");
  const std::vector<std::pair<std::string, std::string>> files = {
      {"box.obj", codex::testing::to_obj(box)},
      {"box_ascii.stl", codex::testing::to_ascii_stl(box)},
      {"box_binary.stl", codex::testing::to_binary_stl(box)}};
  std::mt19937_64 gen(4);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  for (const auto& [name, text] : files) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    const auto loaded = codex::load_mesh_file(dir_ / name);
    EXPECT_TRUE(loaded.repair.closed) << name << ": " << loaded.repair.summary();
    EXPECT_EQ(loaded.mesh.vertices.size(), box.vertices.size()) << name;
    EXPECT_EQ(loaded.mesh.triangles.size(), box.triangles.size()) << name;
    const codex::MeshSdf sdf(loaded.mesh, name);
    EXPECT_EQ(sdf.info().sign_method, codex::MeshSign::kPseudonormal) << name;
    for (int k = 0; k < 200; ++k) {
      const Vector3 p(u(gen), u(gen), u(gen));
      EXPECT_NEAR(sdf.distance(p), expected.distance(p), 1e-8) << name;  // float32 in STL
    }
  }
  // OBJ polygons are triangulated; negative and v/vt/vn indices and a missing material library
  // are fine.
  std::ofstream(dir_ / "quad.obj")
      << "o quad\nmtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\n"
         "s off\nf -4/1/1 -3/1/1 -2/1/1 -1/1/1\n";
  const auto quad = codex::load_mesh_file(dir_ / "quad.obj");
  EXPECT_EQ(quad.mesh.vertices.size(), 4u);
  EXPECT_EQ(quad.mesh.triangles.size(), 2u);
  EXPECT_FALSE(quad.repair.closed);
}

TEST_F(MeshLoading, CorruptedFilesAreRefusedWithTheFileNamed) {
  const std::vector<std::pair<std::string, std::string>> files = {
      {"index.obj", "v 0 0 0\nv 1 0 0\nf 1 2 5\n"},
      {"short.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\n"},
      {"noise.stl", std::string(200, '\x7f')},
      {"empty.ply", ""}};
  for (const auto& [name, text] : files) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    try {
      codex::load_mesh_file(dir_ / name);
      ADD_FAILURE() << name << " loaded";
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find((dir_ / name).string()), std::string::npos) << e.what();
    }
  }
}

// Valid files with random mutations, and random bytes, either load to a usable mesh or throw
// codex::Error: no crash, no other exception, no sanitizer finding in codex's code.
TEST_F(MeshLoading, FuzzedFilesNeverCrash) {
  std::mt19937_64 gen(811);
  const TriangleMesh box = codex::testing::box_mesh(Vector3(1, 2, 3), 2);
  std::ifstream ply_in(dir_ / "sphere.ply", std::ios::binary);
  const std::string ply((std::istreambuf_iterator<char>(ply_in)), std::istreambuf_iterator<char>());
  const std::vector<std::pair<std::string, std::string>> seeds = {
      {"obj", codex::testing::to_obj(box)},
      {"stl", codex::testing::to_ascii_stl(box)},
      {"stl", codex::testing::to_binary_stl(box)},
      {"ply", ply}};
  std::uniform_int_distribution<int> byte(0, 255);
  int loaded = 0, rejected = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto& [ext, seed] = seeds[static_cast<std::size_t>(trial % 4)];
    std::string data = seed;
    if (trial % 10 == 0) {
      data.resize(static_cast<std::size_t>(std::uniform_int_distribution<int>(0, 600)(gen)));
      for (auto& c : data) c = static_cast<char>(byte(gen));
    } else {
      const int edits = std::uniform_int_distribution<int>(1, 8)(gen);
      for (int e = 0; e < edits && !data.empty(); ++e) {
        const std::size_t at = std::uniform_int_distribution<std::size_t>(0, data.size() - 1)(gen);
        switch (byte(gen) % 3) {
          case 0:
            data[at] = static_cast<char>(byte(gen));
            break;
          case 1:
            data.erase(at, std::uniform_int_distribution<std::size_t>(1, 40)(gen));
            break;
          default:
            data.insert(at, 1, static_cast<char>(byte(gen)));
        }
      }
    }
    const auto file = dir_ / ("fuzz." + ext);
    std::ofstream(file, std::ios::binary | std::ios::trunc) << data;
    try {
      const auto mesh = codex::load_mesh_file(file).mesh;
      for (const auto& v : mesh.vertices) ASSERT_TRUE(v.allFinite());
      for (const auto& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
          ASSERT_GE(t(k), 0);
          ASSERT_LT(static_cast<std::size_t>(t(k)), mesh.vertices.size());
        }
      ++loaded;
    } catch (const codex::Error& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      ++rejected;
    }
  }
  std::printf("fuzzed mesh files: %d loaded, %d rejected with codex::Error\n", loaded, rejected);
  EXPECT_GT(loaded, 0);
  EXPECT_GT(rejected, 0);
}

#if defined(CODEX_TEST_SYNTHESIS_JSON)
// What codex-synthesize does with --object mesh:FILE, for every format: the file loaded unrepaired
// and prepared as a MeshObject (as visit_object does for a mesh), then the synthesis request on it:
// candidates, whose contacts lie on the sphere, and an object_model that says the mesh was welded
// and closed. (The request goes through the MeshObject overload, not the ObjectSpec one, so that
// this file instantiates the synthesizer for the mesh's two fields only, not for every primitive.)
TEST_F(MeshLoading, EveryFormatGivesCandidatesThroughTheSynthesisRequest) {
  for (const auto& [format, file] : kFiles) {
    codex::run::SynthesisRequest request;
    request.options.candidates_wanted = 1;
    request.options.num_threads = 2;
    request.options.seed = 4;
    request.options.max_attempts = 60;
    const std::string path = (dir_ / file).string();
    codex::MeshLoadOptions load;
    load.repair = false;  // MeshObject repairs
    codex::MeshObjectOptions mesh_options = request.mesh;
    mesh_options.threads = request.options.num_threads;
    const codex::MeshObject object(codex::load_mesh_file(path, load).mesh, path, mesh_options);
    const auto json = codex::run::synthesize_json(object, request, "mesh:" + path);
    ASSERT_FALSE(json["candidates"].empty()) << file << ": " << json["reason"];
    for (const auto& contact : json["candidates"][0]["contacts"]) {
      const Vector3 p(contact["p"][0].get<double>(), contact["p"][1].get<double>(),
                      contact["p"][2].get<double>());
      EXPECT_NEAR(p.norm(), kRadius, 2e-3) << file;  // 0.5 mm tolerance + the chord error
    }
    EXPECT_EQ(json["object_model"]["kind"], "mesh");
    EXPECT_TRUE(json["object_model"]["repair"]["closed"].get<bool>()) << file;
    EXPECT_EQ(json["object_model"]["sign"], "pseudonormal") << file;
  }
}
#endif

}  // namespace
