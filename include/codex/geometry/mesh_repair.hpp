// Repairing a triangle mesh before use: what real meshes need before an exact signed distance can
// be built on them (textured exports duplicate vertices along UV seams; scans and hand-made models
// carry degenerate, duplicate and inconsistently wound faces).
//
// repair_mesh(mesh, options) does, in order:
//   1. weld: vertices closer than weld_tolerance_m (default: 1e-6 of the bounding-box diagonal)
//      become one (the first of each cluster, in a grid hash of cell size = the tolerance, so
//      every pair within the tolerance is found; chains longer than it may merge transitively);
//   2. drop degenerate faces: two equal corners after welding, or an area below area_tolerance
//      (default: (weld tolerance)^2);
//   3. drop duplicate faces: the same three vertices, either winding (a face and its reverse are a
//      zero-thickness sheet: one of them is kept);
//   4. orient: within each connected component (faces sharing an edge used by exactly two faces),
//      flip faces so that every such edge is traversed once each way; a component that is then
//      closed is turned so that its signed volume is positive (normals outward);
//   5. drop vertices no face uses.
// The report counts each repair and says what remains: boundary edges (used once: the mesh is open
// there), non-manifold edges (used three times or more), components, and whether the result is
// closed and consistently oriented (what MeshSdf's sign needs). Nothing is refused here; callers
// decide what they can use (repair_report.closed for an exact sign).
#pragma once

#include <codex/geometry/triangle_mesh.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <string>
#include <unordered_map>
#include <vector>

namespace codex {

struct MeshRepairOptions {
  double weld_tolerance_m = -1;  // < 0: 1e-6 of the bounding-box diagonal; 0: exact duplicates
  double area_tolerance_m2 = -1;  // < 0: the weld tolerance squared
};

struct MeshRepairReport {
  int welded_vertices = 0;     // vertices merged into another
  int degenerate_faces = 0;    // dropped
  int duplicate_faces = 0;     // dropped
  int flipped_faces = 0;       // re-wound for a consistent orientation
  int unused_vertices = 0;     // dropped
  int components = 0;          // edge-connected components of the result
  int boundary_edges = 0;      // used by one face
  int non_manifold_edges = 0;  // used by three faces or more
  bool consistently_oriented = true;  // every two-face edge traversed once each way
  bool closed = false;  // no boundary or non-manifold edge, consistently oriented, outward
  std::string summary() const {
    return std::to_string(welded_vertices) + " vertices welded, " +
           std::to_string(degenerate_faces) + " degenerate and " +
           std::to_string(duplicate_faces) + " duplicate faces dropped, " +
           std::to_string(flipped_faces) + " faces flipped, " + std::to_string(unused_vertices) +
           " unused vertices dropped; " + std::to_string(components) + " component(s), " +
           std::to_string(boundary_edges) + " boundary and " + std::to_string(non_manifold_edges) +
           " non-manifold edges" + (closed ? ", closed" : ", not closed");
  }
};

namespace detail {

inline std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b)),
             hi = static_cast<std::uint32_t>(std::max(a, b));
  return (std::uint64_t(lo) << 32) | hi;
}

// Signed volume of a set of faces (positive for a closed, outward-wound surface).
inline double signed_volume(const std::vector<Vector3>& vertices,
                            const std::vector<Eigen::Vector3i>& triangles,
                            const std::vector<int>& members) {
  double v = 0;
  for (int f : members) {
    const auto& t = triangles[static_cast<std::size_t>(f)];
    v += vertices[static_cast<std::size_t>(t(0))].dot(
        vertices[static_cast<std::size_t>(t(1))].cross(vertices[static_cast<std::size_t>(t(2))]));
  }
  return v / 6.0;
}

}  // namespace detail

inline MeshRepairReport repair_mesh(TriangleMesh& mesh, const MeshRepairOptions& options = {}) {
  mesh.validate("repair_mesh");
  MeshRepairReport report;
  const std::size_t nv = mesh.vertices.size();
  const Eigen::AlignedBox3d box = mesh.bounds();
  const double diagonal = nv > 0 ? box.diagonal().norm() : 0.0;
  const double tol = options.weld_tolerance_m >= 0 ? options.weld_tolerance_m : 1e-6 * diagonal;
  const double area_tol =
      options.area_tolerance_m2 >= 0 ? options.area_tolerance_m2 : tol * tol;

  // 1. Weld through a grid hash: a vertex is compared with the representatives in its cell and the
  // 26 around it.
  std::vector<int> rep(nv);
  {
    const double cell = tol > 0 ? tol : 1.0;
    std::unordered_map<std::uint64_t, std::vector<int>> grid;
    const auto key = [&](long x, long y, long z) {
      return (std::uint64_t(x & 0x1FFFFF) << 42) | (std::uint64_t(y & 0x1FFFFF) << 21) |
             std::uint64_t(z & 0x1FFFFF);
    };
    for (std::size_t i = 0; i < nv; ++i) {
      const Vector3& v = mesh.vertices[i];
      const Vector3 c = (v - box.min()) / cell;
      const long cx = std::lround(std::floor(c.x())), cy = std::lround(std::floor(c.y())),
                 cz = std::lround(std::floor(c.z()));
      int found = -1;
      for (long dx = -1; dx <= 1 && found < 0; ++dx)
        for (long dy = -1; dy <= 1 && found < 0; ++dy)
          for (long dz = -1; dz <= 1 && found < 0; ++dz) {
            const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
            if (it == grid.end()) continue;
            for (int j : it->second)
              if ((mesh.vertices[static_cast<std::size_t>(j)] - v).norm() <= tol) {
                found = j;
                break;
              }
          }
      if (found >= 0) {
        rep[i] = found;
        ++report.welded_vertices;
      } else {
        rep[i] = static_cast<int>(i);
        grid[key(cx, cy, cz)].push_back(static_cast<int>(i));
      }
    }
  }

  // 2, 3. Degenerate and duplicate faces.
  std::vector<Eigen::Vector3i> faces;
  faces.reserve(mesh.triangles.size());
  {
    std::unordered_map<std::uint64_t, std::vector<int>> seen;  // by sorted corner hash
    for (const auto& t0 : mesh.triangles) {
      const Eigen::Vector3i t(rep[static_cast<std::size_t>(t0(0))], rep[static_cast<std::size_t>(t0(1))],
                              rep[static_cast<std::size_t>(t0(2))]);
      if (t(0) == t(1) || t(1) == t(2) || t(0) == t(2)) {
        ++report.degenerate_faces;
        continue;
      }
      const Vector3& a = mesh.vertices[static_cast<std::size_t>(t(0))];
      const double area = 0.5 * (mesh.vertices[static_cast<std::size_t>(t(1))] - a)
                                    .cross(mesh.vertices[static_cast<std::size_t>(t(2))] - a)
                                    .norm();
      if (!(area > area_tol)) {
        ++report.degenerate_faces;
        continue;
      }
      std::array<int, 3> s{t(0), t(1), t(2)};
      std::sort(s.begin(), s.end());
      const std::uint64_t h = (std::uint64_t(s[0]) * 73856093u) ^ (std::uint64_t(s[1]) * 19349663u) ^
                              (std::uint64_t(s[2]) * 83492791u);
      bool duplicate = false;
      for (int f : seen[h]) {
        std::array<int, 3> o{faces[static_cast<std::size_t>(f)](0), faces[static_cast<std::size_t>(f)](1),
                             faces[static_cast<std::size_t>(f)](2)};
        std::sort(o.begin(), o.end());
        if (o == s) {
          duplicate = true;
          break;
        }
      }
      if (duplicate) {
        ++report.duplicate_faces;
        continue;
      }
      seen[h].push_back(static_cast<int>(faces.size()));
      faces.push_back(t);
    }
  }

  // 4. Orientation, component by component, across edges used by exactly two faces.
  std::unordered_map<std::uint64_t, std::vector<int>> edge_faces;
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k)
      edge_faces[detail::edge_key(faces[f](k), faces[f]((k + 1) % 3))].push_back(static_cast<int>(f));
  for (const auto& [edge, list] : edge_faces) {
    if (list.size() == 1) ++report.boundary_edges;
    if (list.size() > 2) ++report.non_manifold_edges;
  }
  // Does face f traverse a -> b?
  const auto traverses = [&](int f, int a, int b) {
    const auto& t = faces[static_cast<std::size_t>(f)];
    for (int k = 0; k < 3; ++k)
      if (t(k) == a && t((k + 1) % 3) == b) return true;
    return false;
  };
  const std::vector<Eigen::Vector3i> wound_as_given = faces;
  std::vector<int> component(faces.size(), -1);
  for (std::size_t start = 0; start < faces.size(); ++start) {
    if (component[start] >= 0) continue;
    const int id = report.components++;
    std::vector<int> members{static_cast<int>(start)};
    std::queue<int> open;
    open.push(static_cast<int>(start));
    component[start] = id;
    bool closed_component = true;
    while (!open.empty()) {
      const int f = open.front();
      open.pop();
      for (int k = 0; k < 3; ++k) {
        const int a = faces[static_cast<std::size_t>(f)](k), b = faces[static_cast<std::size_t>(f)]((k + 1) % 3);
        const auto& list = edge_faces[detail::edge_key(a, b)];
        if (list.size() != 2) {
          closed_component = false;
          continue;
        }
        const int g = list[0] == f ? list[1] : list[0];
        if (component[static_cast<std::size_t>(g)] >= 0) {
          if (traverses(g, a, b)) report.consistently_oriented = false;  // a Moebius-like twist
          continue;
        }
        if (traverses(g, a, b))  // the same direction as f: flip g
          std::swap(faces[static_cast<std::size_t>(g)](1), faces[static_cast<std::size_t>(g)](2));
        component[static_cast<std::size_t>(g)] = id;
        members.push_back(g);
        open.push(g);
      }
    }
    if (closed_component && detail::signed_volume(mesh.vertices, faces, members) < 0)
      for (int f : members)
        std::swap(faces[static_cast<std::size_t>(f)](1), faces[static_cast<std::size_t>(f)](2));
  }
  for (std::size_t f = 0; f < faces.size(); ++f)  // wound differently from the input
    report.flipped_faces += !traverses(static_cast<int>(f), wound_as_given[f](0), wound_as_given[f](1));
  report.closed = report.boundary_edges == 0 && report.non_manifold_edges == 0 &&
                  report.consistently_oriented && !faces.empty();

  // 5. Compact the vertices.
  std::vector<int> remap(nv, -1);
  TriangleMesh out;
  for (auto& t : faces)
    for (int k = 0; k < 3; ++k) {
      int& r = remap[static_cast<std::size_t>(t(k))];
      if (r < 0) {
        r = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[static_cast<std::size_t>(t(k))]);
      }
      t(k) = r;
    }
  report.unused_vertices = static_cast<int>(nv) - report.welded_vertices -
                           static_cast<int>(out.vertices.size());
  out.triangles = std::move(faces);
  mesh = std::move(out);
  return report;
}

}  // namespace codex
