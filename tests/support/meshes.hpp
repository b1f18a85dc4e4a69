// Tessellated test meshes: a UV sphere with fan caps and a box with subdivided faces, both closed
// and counter-clockwise seen from outside, and writers for OBJ and STL text.
#pragma once

#include <codex/geometry/triangle_mesh.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <numbers>
#include <sstream>
#include <utility>
#include <vector>

namespace codex::testing {

// 2 * lon * (lat - 2) + 2 * lon triangles.
inline TriangleMesh uv_sphere(double radius, int lat, int lon) {
  TriangleMesh m;
  m.vertices.push_back(Vector3(0, 0, radius));
  for (int i = 1; i < lat; ++i) {
    const double theta = std::numbers::pi * i / lat;
    for (int j = 0; j < lon; ++j) {
      const double phi = 2 * std::numbers::pi * j / lon;
      m.vertices.push_back(radius * Vector3(std::sin(theta) * std::cos(phi),
                                            std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  m.vertices.push_back(Vector3(0, 0, -radius));
  const int south = static_cast<int>(m.vertices.size()) - 1;
  const auto ring = [&](int i, int j) { return 1 + (i - 1) * lon + (j % lon); };
  for (int j = 0; j < lon; ++j) m.triangles.emplace_back(0, ring(1, j), ring(1, j + 1));
  for (int i = 1; i + 1 < lat; ++i)
    for (int j = 0; j < lon; ++j) {
      m.triangles.emplace_back(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      m.triangles.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  for (int j = 0; j < lon; ++j)
    m.triangles.emplace_back(south, ring(lat - 1, j + 1), ring(lat - 1, j));
  return m;
}

// Box [-h, h] with n x n quads per face.
inline TriangleMesh box_mesh(const Vector3& h, int n) {
  TriangleMesh m;
  std::map<std::array<long, 3>, int> ids;
  const auto vertex = [&](const Vector3& v) {
    const std::array<long, 3> key = {std::lround(v.x() * 1e9), std::lround(v.y() * 1e9),
                                     std::lround(v.z() * 1e9)};
    auto [it, inserted] = ids.try_emplace(key, static_cast<int>(m.vertices.size()));
    if (inserted) m.vertices.push_back(v);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (double s : {-1.0, 1.0}) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      const auto point = [&](int a, int b) {
        Vector3 p;
        p(axis) = s * h(axis);
        p(u) = h(u) * (2.0 * a / n - 1.0);
        p(w) = h(w) * (2.0 * b / n - 1.0);
        return vertex(p);
      };
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          int v00 = point(a, b), v10 = point(a + 1, b), v11 = point(a + 1, b + 1),
              v01 = point(a, b + 1);
          // (u, w, axis) is right-handed, so u x w points along +axis: flip for the -axis face.
          if (s > 0) {
            m.triangles.emplace_back(v00, v10, v11);
            m.triangles.emplace_back(v00, v11, v01);
          } else {
            m.triangles.emplace_back(v00, v11, v10);
            m.triangles.emplace_back(v00, v01, v11);
          }
        }
    }
  return m;
}

inline std::string to_obj(const TriangleMesh& m) {
  std::ostringstream out;
  out.precision(17);
  out << "# test mesh\n";
  for (const auto& v : m.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : m.triangles)
    out << "f " << t(0) + 1 << "//1 " << t(1) + 1 << ' ' << t(2) + 1 << "/2\n";
  return out.str();
}

inline std::string to_ascii_stl(const TriangleMesh& m) {
  std::ostringstream out;
  out.precision(9);
  out << "solid test\n";
  for (const auto& t : m.triangles) {
    out << " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vector3& v = m.vertices[static_cast<std::size_t>(t(k))];
      out << "   vertex " << float(v.x()) << ' ' << float(v.y()) << ' ' << float(v.z()) << '\n';
    }
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid test\n";
  return out.str();
}

inline std::string to_binary_stl(const TriangleMesh& m) {
  std::string out(80, ' ');
  out.replace(0, 5, "solid");  // exporters do this; the size must still identify it as binary
  const std::uint32_t n = static_cast<std::uint32_t>(m.triangles.size());
  out.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : m.triangles) {
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c)
        rec[3 + 3 * k + c] = float(m.vertices[static_cast<std::size_t>(t(k))](c));
    out.append(reinterpret_cast<const char*>(rec), 48);
    out.append(2, '\0');
  }
  return out;
}

// An open cup: the side of a cylinder of the given radius from z = 0 to z = height and a bottom
// disc, no lid; wound counter-clockwise seen from outside the cup's wall and below its bottom.
inline TriangleMesh open_cup(double radius, double height, int segments, int rings) {
  TriangleMesh m;
  const auto side = [&](int i, int j) { return i * segments + (j % segments); };
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      m.vertices.push_back(Vector3(radius * std::cos(phi), radius * std::sin(phi),
                                   height * i / rings));
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.triangles.emplace_back(side(i, j), side(i, j + 1), side(i + 1, j + 1));
      m.triangles.emplace_back(side(i, j), side(i + 1, j + 1), side(i + 1, j));
    }
  const int centre = static_cast<int>(m.vertices.size());
  m.vertices.push_back(Vector3::Zero());
  for (int j = 0; j < segments; ++j) m.triangles.emplace_back(centre, side(0, j + 1), side(0, j));
  return m;
}

// A UV sphere as textured exports store it: every ring has its own copy of the seam vertex
// (longitude 0 and 2 pi), so the mesh is open along the seam as indexed although closed in space.
// The triangles that would be degenerate at the poles are left out.
inline TriangleMesh seamed_uv_sphere(double r, int rings, int segments) {
  TriangleMesh m;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j <= segments; ++j) {
      const double th = std::numbers::pi * i / rings, ph = 2 * std::numbers::pi * j / segments;
      m.vertices.emplace_back(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph),
                              r * std::cos(th));
    }
  const auto id = [&](int i, int j) { return i * (segments + 1) + j; };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      if (i + 1 < rings) m.triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      if (i > 0) m.triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

// A closed surface of revolution about z: the profile (radius, z) pairs, from the axis at the
// bottom round to the axis at the top (first and last radius 0), swept through `segments` steps;
// counter-clockwise seen from outside when the profile runs bottom to top on its outer side. A cup
// is (0, 0), (R, 0), (R, H), (r, H), (r, t), (0, t): outer wall up, rim, inner wall down, floor.
inline TriangleMesh lathe(const std::vector<std::pair<double, double>>& profile, int segments) {
  TriangleMesh m;
  const int n = static_cast<int>(profile.size());
  std::vector<int> first(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    first[static_cast<std::size_t>(i)] = static_cast<int>(m.vertices.size());
    const auto [r, z] = profile[static_cast<std::size_t>(i)];
    if (r == 0) {
      m.vertices.emplace_back(0, 0, z);
      continue;
    }
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      m.vertices.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
  }
  const auto at = [&](int i, int j) {
    return profile[static_cast<std::size_t>(i)].first == 0
               ? first[static_cast<std::size_t>(i)]
               : first[static_cast<std::size_t>(i)] + (j % segments);
  };
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = at(i, j), b = at(i, j + 1), c = at(i + 1, j + 1), d = at(i + 1, j);
      if (a != b) m.triangles.emplace_back(a, b, c);
      if (c != d) m.triangles.emplace_back(a, c, d);
    }
  return m;
}

}  // namespace codex::testing
