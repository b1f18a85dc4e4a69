#include <codex/geometry/triangle_mesh.hpp>

#include <gtest/gtest.h>

#include <random>

#include "../support/meshes.hpp"

namespace {

using codex::TriangleMesh;

void expect_same(const TriangleMesh& a, const TriangleMesh& b, double tol) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  // STL re-indexes merged vertices: compare triangles by their corner positions.
  for (std::size_t t = 0; t < a.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR((a.vertices[a.triangles[t](k)] - b.vertices[b.triangles[t](k)]).norm(), 0.0, tol);
}

TEST(MeshReaders, ObjAndBothStlFormsRoundTrip) {
  const TriangleMesh box = codex::testing::box_mesh(codex::Vector3(0.05, 0.03, 0.02), 3);
  std::istringstream obj(codex::testing::to_obj(box));
  expect_same(codex::parse_obj(obj, "box.obj"), box, 1e-15);
  expect_same(codex::parse_stl(codex::testing::to_ascii_stl(box), "box.stl"), box, 1e-8);
  expect_same(codex::parse_stl(codex::testing::to_binary_stl(box), "box.stl"), box, 1e-8);
}

TEST(MeshReaders, ObjPolygonsNegativeIndicesAndOtherRecords) {
  std::istringstream obj(
      "o quad\nmtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\ns off\nf -4/1/1 "
      "-3/1/1 -2/1/1 -1/1/1\n");
  const TriangleMesh m = codex::parse_obj(obj, "quad.obj");
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[1], Eigen::Vector3i(0, 2, 3));
}

void expect_error(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    FAIL() << "accepted input that should fail with '" << fragment << "'";
  } catch (const codex::Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(MeshReaders, CorruptedFilesNameTheFileAndLineOrOffset) {
  expect_error(
      [] {
        std::istringstream s("v 0 0 0\nv 1 0 x\n");
        codex::parse_obj(s, "a.obj");
      },
      "a.obj:2: bad vertex coordinate 'x'");
  expect_error(
      [] {
        std::istringstream s("v 0 0 0\nv 1 0 0\nf 1 2 5\n");
        codex::parse_obj(s, "b.obj");
      },
      "b.obj:3: face index 5 out of range");
  expect_error(
      [] {
        std::istringstream s("v 0 0 0\nf 1 2\n");
        codex::parse_obj(s, "c.obj");
      },
      "c.obj:2: face needs at least three");
  expect_error(
      [] {
        std::istringstream s("v 0 0 0\n");
        codex::parse_obj(s, "d.obj");
      },
      "d.obj: no faces");
  const TriangleMesh box = codex::testing::box_mesh(codex::Vector3(1, 1, 1), 1);
  std::string bin = codex::testing::to_binary_stl(box);
  bin.resize(bin.size() - 7);
  bin.replace(0, 5, "xxxxx");
  expect_error([&] { codex::parse_stl(bin, "e.stl"); }, "e.stl: binary STL declares 12 triangles");
  std::string ascii = codex::testing::to_ascii_stl(box);
  ascii.replace(ascii.find("vertex") + 7, 1, "q");
  expect_error([&] { codex::parse_stl(ascii, "f.stl"); }, "f.stl:4: bad vertex coordinate");
  expect_error(
      [] {
        codex::parse_stl("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\n",
                         "g.stl");
      },
      "g.stl:5: facet has 1 vertices");
  expect_error([] { codex::load_mesh("/nonexistent/h.obj"); },
               "cannot open mesh file '/nonexistent/h.obj'");
}

// Random bytes, and valid files with random mutations, must either parse or throw codex::Error:
// no crash, no other exception, no sanitizer finding.
TEST(MeshReaders, FuzzedInputNeverCrashes) {
  std::mt19937_64 gen(811);
  const TriangleMesh box = codex::testing::box_mesh(codex::Vector3(1, 2, 3), 2);
  const std::vector<std::string> seeds = {codex::testing::to_obj(box),
                                          codex::testing::to_ascii_stl(box),
                                          codex::testing::to_binary_stl(box)};
  std::uniform_int_distribution<int> byte(0, 255);
  int parsed = 0, rejected = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string data;
    if (trial % 4 == 0) {
      data.resize(static_cast<std::size_t>(std::uniform_int_distribution<int>(0, 600)(gen)));
      for (auto& c : data) c = static_cast<char>(byte(gen));
      if (trial % 8 == 0) data.replace(0, std::min<std::size_t>(5, data.size()), "solid");
    } else {
      data = seeds[static_cast<std::size_t>(trial % 3)];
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
    try {
      TriangleMesh mesh;
      if (trial % 2 == 0) {
        std::istringstream in(data);
        mesh = codex::parse_obj(in, "fuzz.obj");
      } else {
        mesh = codex::parse_stl(data, "fuzz.stl");
      }
      // What parses is a usable mesh: finite vertices, every index in range.
      for (const auto& v : mesh.vertices) ASSERT_TRUE(v.allFinite());
      for (const auto& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
          ASSERT_GE(t(k), 0);
          ASSERT_LT(static_cast<std::size_t>(t(k)), mesh.vertices.size());
        }
      ++parsed;
    } catch (const codex::Error& e) {
      // A refusal names the input.
      ASSERT_TRUE(std::string(e.what()).find("fuzz.") != std::string::npos) << e.what();
      ++rejected;
    }
  }
  // Both outcomes occurred, so both checks above were exercised.
  EXPECT_GT(rejected, 100);
  EXPECT_GT(parsed, 30);
}

}  // namespace
