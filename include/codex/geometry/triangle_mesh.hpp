// Triangle meshes and their readers: Wavefront OBJ (v and f records; polygons are fanned into
// triangles; 1-based, negative and v/vt/vn indices), binary STL and ASCII STL (vertices are merged
// when they coincide exactly, so that an STL's triangle soup becomes an indexed, closed mesh).
//
// Malformed files throw codex::Error naming the file and the line (OBJ, ASCII STL) or byte offset
// (binary STL). Nothing in here checks that a mesh is closed: mesh_sdf.hpp does, where it matters.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <array>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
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

namespace detail {

inline bool parse_number(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(out);
}

inline std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    std::size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

// Merges exactly coinciding vertices (STL stores every triangle's corners separately).
struct VertexMerger {
  std::map<std::array<double, 3>, int> index;
  int add(TriangleMesh& mesh, const Vector3& v) {
    const auto [it, inserted] =
        index.try_emplace({v.x(), v.y(), v.z()}, static_cast<int>(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(v);
    return it->second;
  }
};

}  // namespace detail

// Parses OBJ text; `source` names it in errors.
inline TriangleMesh parse_obj(std::istream& in, const std::string& source) {
  TriangleMesh mesh;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto where = [&] { return source + ":" + std::to_string(number) + ": "; };
    const auto tokens = detail::split_whitespace(line);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    if (tokens[0] == "v") {
      if (tokens.size() < 4) throw Error(where() + "vertex needs three coordinates");
      Vector3 v;
      for (int k = 0; k < 3; ++k)
        if (!detail::parse_number(tokens[static_cast<std::size_t>(k) + 1], v(k)))
          throw Error(where() + "bad vertex coordinate '" +
                      std::string(tokens[static_cast<std::size_t>(k) + 1]) + "'");
      mesh.vertices.push_back(v);
    } else if (tokens[0] == "f") {
      if (tokens.size() < 4) throw Error(where() + "face needs at least three vertices");
      std::vector<int> idx;
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        const std::string_view first = tokens[k].substr(0, tokens[k].find('/'));
        long value = 0;
        const auto [end, ec] = std::from_chars(first.data(), first.data() + first.size(), value);
        if (ec != std::errc() || end != first.data() + first.size() || value == 0)
          throw Error(where() + "bad face index '" + std::string(tokens[k]) + "'");
        const long n = static_cast<long>(mesh.vertices.size());
        const long i = value > 0 ? value - 1 : n + value;
        if (i < 0 || i >= n)
          throw Error(where() + "face index " + std::to_string(value) + " out of range (" +
                      std::to_string(n) + " vertices so far)");
        idx.push_back(static_cast<int>(i));
      }
      for (std::size_t k = 1; k + 1 < idx.size(); ++k)
        mesh.triangles.emplace_back(idx[0], idx[k], idx[k + 1]);
    }
    // Other records (vt, vn, o, g, s, usemtl, mtllib, l, ...) carry nothing the geometry needs.
  }
  if (mesh.triangles.empty()) throw Error(source + ": no faces");
  mesh.validate(source);
  return mesh;
}

inline TriangleMesh parse_stl(const std::string& bytes, const std::string& source) {
  // Binary STL: 80-byte header, uint32 count, 50 bytes per triangle. An ASCII file starts with
  // "solid"; some binary exporters write "solid" into the header too, so the size decides.
  const bool maybe_ascii = bytes.compare(0, 5, "solid") == 0;
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    const bool sized_binary = bytes.size() == 84 + std::size_t(count) * 50;
    if (sized_binary || !maybe_ascii) {
      if (!sized_binary)
        throw Error(source + ": binary STL declares " + std::to_string(count) +
                    " triangles (needs " + std::to_string(84 + std::size_t(count) * 50) +
                    " bytes) but has " + std::to_string(bytes.size()) +
                    " bytes; truncated at offset " +
                    std::to_string(std::min<std::size_t>(bytes.size(), 84)));
      TriangleMesh mesh;
      detail::VertexMerger merge;
      for (std::uint32_t t = 0; t < count; ++t) {
        const std::size_t base = 84 + std::size_t(t) * 50 + 12;  // skip the stored normal
        int idx[3];
        for (int k = 0; k < 3; ++k) {
          float xyz[3];
          std::memcpy(xyz, bytes.data() + base + 12 * k, 12);
          const Vector3 v(xyz[0], xyz[1], xyz[2]);
          if (!v.allFinite())
            throw Error(source + ": non-finite vertex at byte offset " +
                        std::to_string(base + 12 * k));
          idx[k] = merge.add(mesh, v);
        }
        mesh.triangles.emplace_back(idx[0], idx[1], idx[2]);
      }
      if (mesh.triangles.empty()) throw Error(source + ": no triangles");
      return mesh;
    }
  }
  if (!maybe_ascii)
    throw Error(source + ": not an STL file (too short for binary, no 'solid' header)");
  TriangleMesh mesh;
  detail::VertexMerger merge;
  std::istringstream in(bytes);
  std::string line;
  std::vector<int> corner;
  bool in_loop = false;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto where = [&] { return source + ":" + std::to_string(number) + ": "; };
    const auto tokens = detail::split_whitespace(line);
    if (tokens.empty()) continue;
    if (tokens[0] == "outer") {
      in_loop = true;
      corner.clear();
    } else if (tokens[0] == "vertex") {
      if (!in_loop) throw Error(where() + "vertex outside a loop");
      if (tokens.size() != 4) throw Error(where() + "vertex needs three coordinates");
      Vector3 v;
      for (int k = 0; k < 3; ++k)
        if (!detail::parse_number(tokens[static_cast<std::size_t>(k) + 1], v(k)))
          throw Error(where() + "bad vertex coordinate '" +
                      std::string(tokens[static_cast<std::size_t>(k) + 1]) + "'");
      corner.push_back(merge.add(mesh, v));
    } else if (tokens[0] == "endloop") {
      if (corner.size() != 3)
        throw Error(where() + "facet has " + std::to_string(corner.size()) + " vertices, not 3");
      mesh.triangles.emplace_back(corner[0], corner[1], corner[2]);
      in_loop = false;
    } else if (tokens[0] != "solid" && tokens[0] != "facet" && tokens[0] != "endfacet" &&
               tokens[0] != "endsolid") {
      throw Error(where() + "unexpected '" + std::string(tokens[0]) + "'");
    }
  }
  if (in_loop) throw Error(source + ": file ends inside a facet");
  if (mesh.triangles.empty()) throw Error(source + ": no triangles");
  return mesh;
}

// Loads .obj or .stl (by extension, case-insensitive).
inline TriangleMesh load_mesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open mesh file '" + path.string() + "'");
  if (ext == ".obj") return parse_obj(in, path.string());
  if (ext == ".stl") {
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return parse_stl(bytes, path.string());
  }
  throw Error("mesh file '" + path.string() + "': unknown extension (expected .obj or .stl)");
}

}  // namespace codex
