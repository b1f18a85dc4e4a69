// Signed distance to a closed triangle mesh, exact to the mesh, and a precomputed grid version.
//
// MeshSdf: the unsigned distance is the distance to the closest point over all triangles, found
// with an axis-aligned bounding-volume hierarchy; the sign comes from the angle-weighted
// pseudonormal of the closest feature (face, edge or vertex; Baerentzen & Aanaes 2005), which is
// exact for closed, consistently oriented meshes. The constructor checks that: every edge must be
// shared by exactly two triangles that traverse it in opposite directions, and no triangle may have
// zero area; a mesh that fails gets a codex::Error naming the first bad edge or triangle (there is
// no silent fallback: an open mesh has no inside). The gradient is (p - closest) / distance,
// signed; the Hessian is the central difference of the gradient (finite_difference_hessian).
//
// GridSdf: MeshSdf (or any field) sampled on a regular grid of spacing h over the bounds plus
// padding, trilinearly interpolated. Inside the grid |grid(p) - sdf(p)| <= sqrt(3) h: the
// interpolant is a convex combination of corner values and the SDF is 1-Lipschitz, so each corner
// value is within |corner - p| <= sqrt(3) h of sdf(p). (In practice the error is far smaller away
// from edges; the tests measure it.) Outside the grid the value is the clamped point's plus the
// distance to the grid box.
#pragma once

#include <codex/geometry/signed_distance.hpp>
#include <codex/geometry/triangle_mesh.hpp>

#include <algorithm>
#include <array>
#include <numeric>
#include <unordered_map>

namespace codex {

class MeshSdf {
 public:
  explicit MeshSdf(TriangleMesh mesh, const std::string& source = "mesh") : mesh_(std::move(mesh)) {
    mesh_.validate(source);
    if (mesh_.triangles.empty()) throw Error(source + ": no triangles");
    build_normals(source);
    build_bvh();
  }

  const TriangleMesh& mesh() const { return mesh_; }

  struct Closest {
    Vector3 point = Vector3::Zero();
    double squared_distance = std::numeric_limits<double>::infinity();
    int triangle = -1;
    int feature = 0;  // 0 face, 1..3 edge (v0v1, v1v2, v2v0), 4..6 vertex 0..2
  };

  Closest closest(const Vector3& p) const {
    Closest best;
    std::array<int, 128> stack;
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
      if (node.box.squaredExteriorDistance(p) >= best.squared_distance) continue;
      if (node.count > 0) {
        for (int k = 0; k < node.count; ++k) {
          const int t = order_[static_cast<std::size_t>(node.first + k)];
          int feature;
          const Vector3 c = closest_on_triangle(p, t, feature);
          const double d2 = (p - c).squaredNorm();
          if (d2 < best.squared_distance) best = {c, d2, t, feature};
        }
        continue;
      }
      // Visit the nearer child first.
      const int a = node.left, b = node.right;
      const double da = nodes_[static_cast<std::size_t>(a)].box.squaredExteriorDistance(p);
      const double db = nodes_[static_cast<std::size_t>(b)].box.squaredExteriorDistance(p);
      if (top + 2 > static_cast<int>(stack.size()))
        throw Error("MeshSdf: BVH deeper than its traversal stack");
      if (da < db) {
        stack[top++] = b;
        stack[top++] = a;
      } else {
        stack[top++] = a;
        stack[top++] = b;
      }
    }
    return best;
  }

  double distance(const Vector3& p) const {
    const Closest c = closest(p);
    return sign(p, c) * std::sqrt(c.squared_distance);
  }
  Vector3 gradient(const Vector3& p) const {
    const Closest c = closest(p);
    const double d = std::sqrt(c.squared_distance);
    const Vector3 n = feature_normal(c);
    if (d < 1e-12) return n.normalized();
    return sign(p, c) * (p - c.point) / d;
  }
  Matrix3 hessian(const Vector3& p) const { return finite_difference_hessian(*this, p); }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1, first = 0, count = 0;
  };

  double sign(const Vector3& p, const Closest& c) const {
    return (p - c.point).dot(feature_normal(c)) < 0 ? -1.0 : 1.0;
  }

  Vector3 feature_normal(const Closest& c) const {
    const auto& tri = mesh_.triangles[static_cast<std::size_t>(c.triangle)];
    if (c.feature == 0) return face_normal_[static_cast<std::size_t>(c.triangle)];
    if (c.feature <= 3) {
      const int a = tri((c.feature - 1) % 3), b = tri(c.feature % 3);
      return edge_normal_.at(edge_key(a, b));
    }
    return vertex_normal_[static_cast<std::size_t>(tri(c.feature - 4))];
  }

  static std::uint64_t edge_key(int a, int b) {
    const auto lo = static_cast<std::uint64_t>(std::min(a, b)),
               hi = static_cast<std::uint64_t>(std::max(a, b));
    return (lo << 32) | hi;
  }

  void build_normals(const std::string& source) {
    const std::size_t nt = mesh_.triangles.size();
    face_normal_.resize(nt);
    vertex_normal_.assign(mesh_.vertices.size(), Vector3::Zero());
    std::unordered_map<std::uint64_t, std::array<int, 2>>
        edge_use;  // key -> (+1 a<b uses, -1 uses)
    for (std::size_t t = 0; t < nt; ++t) {
      const auto& f = mesh_.triangles[t];
      const Vector3 &a = mesh_.vertices[static_cast<std::size_t>(f(0))],
                    &b = mesh_.vertices[static_cast<std::size_t>(f(1))],
                    &c = mesh_.vertices[static_cast<std::size_t>(f(2))];
      const Vector3 n = (b - a).cross(c - a);
      const double scale = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), 1e-300});
      if (!(n.norm() > 1e-12 * scale))
        throw Error(source + ": triangle " + std::to_string(t) + " has zero area (degenerate)");
      face_normal_[t] = n.normalized();
      for (int k = 0; k < 3; ++k) {
        const int i = f(k), j = f((k + 1) % 3);
        auto& use = edge_use[edge_key(i, j)];
        use[i < j ? 0 : 1] += 1;
        // Angle-weighted vertex pseudonormal.
        const Vector3& v = mesh_.vertices[static_cast<std::size_t>(i)];
        const Vector3 e1 = (mesh_.vertices[static_cast<std::size_t>(j)] - v).normalized();
        const Vector3 e2 =
            (mesh_.vertices[static_cast<std::size_t>(f((k + 2) % 3))] - v).normalized();
        vertex_normal_[static_cast<std::size_t>(i)] +=
            std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)) * face_normal_[t];
      }
    }
    for (const auto& [key, use] : edge_use) {
      if (use[0] != 1 || use[1] != 1) {
        const int lo = static_cast<int>(key >> 32), hi = static_cast<int>(key & 0xffffffffu);
        throw Error(source + ": mesh is not closed and consistently oriented: edge (" +
                    std::to_string(lo) + ", " + std::to_string(hi) + ") is used " +
                    std::to_string(use[0]) + " time(s) as " + std::to_string(lo) + "->" +
                    std::to_string(hi) + " and " + std::to_string(use[1]) +
                    " time(s) the other way (needs 1 and 1)");
      }
    }
    // A closed, consistently oriented mesh encloses a volume whose sign says which way its faces
    // wind: negative when they wind clockwise seen from outside (normals pointing in), which would
    // turn the whole field's sign around; refused with the fix named.
    double six_volume = 0;
    for (const auto& f : mesh_.triangles)
      six_volume += mesh_.vertices[static_cast<std::size_t>(f(0))].dot(
          mesh_.vertices[static_cast<std::size_t>(f(1))].cross(
              mesh_.vertices[static_cast<std::size_t>(f(2))]));
    if (six_volume < 0)
      throw Error(source + ": mesh is inside out: its faces wind clockwise seen from outside "
                           "(enclosed volume " + detail::format_value(six_volume / 6) +
                  " m^3 is negative); reverse every face's vertex order");
    for (std::size_t t = 0; t < nt; ++t) {
      const auto& f = mesh_.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const auto key = edge_key(f(k), f((k + 1) % 3));
        // (operator[] would default-construct an uninitialised Eigen vector)
        edge_normal_.try_emplace(key, Vector3::Zero()).first->second += face_normal_[t];
      }
    }
  }

  void build_bvh() {
    const std::size_t nt = mesh_.triangles.size();
    order_.resize(nt);
    std::iota(order_.begin(), order_.end(), 0);
    centroid_.resize(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      const auto& f = mesh_.triangles[t];
      centroid_[t] = (mesh_.vertices[static_cast<std::size_t>(f(0))] +
                      mesh_.vertices[static_cast<std::size_t>(f(1))] +
                      mesh_.vertices[static_cast<std::size_t>(f(2))]) /
                     3.0;
    }
    nodes_.reserve(2 * nt / 2 + 1);
    build_node(0, static_cast<int>(nt));
  }

  int build_node(int first, int count) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Eigen::AlignedBox3d box, centroids;
    for (int k = 0; k < count; ++k) {
      const int t = order_[static_cast<std::size_t>(first + k)];
      for (int v = 0; v < 3; ++v)
        box.extend(mesh_.vertices[static_cast<std::size_t>(
            mesh_.triangles[static_cast<std::size_t>(t)](v))]);
      centroids.extend(centroid_[static_cast<std::size_t>(t)]);
    }
    nodes_[static_cast<std::size_t>(index)].box = box;
    if (count <= 4) {
      nodes_[static_cast<std::size_t>(index)].first = first;
      nodes_[static_cast<std::size_t>(index)].count = count;
      return index;
    }
    Eigen::Index axis;
    centroids.sizes().maxCoeff(&axis);
    const int mid = first + count / 2;
    std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                     [&](int a, int b) {
                       return centroid_[static_cast<std::size_t>(a)](axis) <
                              centroid_[static_cast<std::size_t>(b)](axis);
                     });
    const int left = build_node(first, mid - first);
    const int right = build_node(mid, first + count - mid);
    nodes_[static_cast<std::size_t>(index)].left = left;
    nodes_[static_cast<std::size_t>(index)].right = right;
    return index;
  }

  // Ericson, Real-Time Collision Detection, 5.1.5, reporting which feature holds the closest point.
  Vector3 closest_on_triangle(const Vector3& p, int t, int& feature) const {
    const auto& f = mesh_.triangles[static_cast<std::size_t>(t)];
    const Vector3 &a = mesh_.vertices[static_cast<std::size_t>(f(0))],
                  &b = mesh_.vertices[static_cast<std::size_t>(f(1))],
                  &c = mesh_.vertices[static_cast<std::size_t>(f(2))];
    const Vector3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return feature = 4, a;
    const Vector3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return feature = 5, b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return feature = 1, Vector3(a + d1 / (d1 - d3) * ab);
    const Vector3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return feature = 6, c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return feature = 3, Vector3(a + d2 / (d2 - d6) * ac);
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
      return feature = 2, Vector3(b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b));
    const double denom = 1.0 / (va + vb + vc);
    feature = 0;
    return a + ab * (vb * denom) + ac * (vc * denom);
  }

  TriangleMesh mesh_;
  std::vector<Vector3> face_normal_, vertex_normal_, centroid_;
  std::unordered_map<std::uint64_t, Vector3> edge_normal_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

class GridSdf {
 public:
  // Samples `field` on a grid of the given spacing covering `bounds` grown by `padding` (metres).
  template <SignedDistanceField F>
  GridSdf(const F& field, const Eigen::AlignedBox3d& bounds, double spacing, double padding)
      : h_(spacing) {
    detail::require_positive("GridSdf spacing", spacing);
    if (!(padding >= 0))
      detail::throw_bad_argument("GridSdf padding", detail::format_value(padding), "must be >= 0");
    origin_ = bounds.min() - Vector3::Constant(padding);
    const Vector3 extent = bounds.sizes() + Vector3::Constant(2 * padding);
    for (int k = 0; k < 3; ++k) n_[k] = static_cast<int>(std::ceil(extent(k) / h_)) + 1;
    const double cells = double(n_[0]) * n_[1] * n_[2];
    if (cells > 2e8)
      throw Error("GridSdf: " + std::to_string(cells) +
                  " samples is too many; use a coarser spacing");
    values_.resize(static_cast<std::size_t>(cells));
    for (int z = 0; z < n_[2]; ++z)
      for (int y = 0; y < n_[1]; ++y)
        for (int x = 0; x < n_[0]; ++x)
          values_[index(x, y, z)] = field.distance(origin_ + h_ * Vector3(x, y, z));
    box_ = Eigen::AlignedBox3d(origin_, origin_ + h_ * Vector3(n_[0] - 1, n_[1] - 1, n_[2] - 1));
  }

  double spacing() const { return h_; }
  double error_bound() const { return std::sqrt(3.0) * h_; }  // inside the grid
  const Eigen::AlignedBox3d& box() const { return box_; }

  double distance(const Vector3& p) const {
    const Vector3 q = p.cwiseMax(box_.min()).cwiseMin(box_.max());
    return interpolate(q, nullptr) + (p - q).norm();
  }
  // Gradient of the interpolant (outside the grid, plus the direction away from the box).
  Vector3 gradient(const Vector3& p) const {
    const Vector3 q = p.cwiseMax(box_.min()).cwiseMin(box_.max());
    Vector3 g;
    interpolate(q, &g);
    const Vector3 out = p - q;
    if (out.norm() > 0) g += out.normalized();
    return g;
  }
  Matrix3 hessian(const Vector3& p) const { return finite_difference_hessian(*this, p, 1e-3 * h_); }

 private:
  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(n_[0]) *
               (static_cast<std::size_t>(y) +
                static_cast<std::size_t>(n_[1]) * static_cast<std::size_t>(z));
  }
  double interpolate(const Vector3& q, Vector3* grad) const {
    const Vector3 u = (q - origin_) / h_;
    int i[3];
    double t[3];
    for (int k = 0; k < 3; ++k) {
      i[k] = std::clamp(static_cast<int>(std::floor(u(k))), 0, n_[k] - 2);
      t[k] = u(k) - i[k];
    }
    double c[2][2][2];
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx)
          c[dx][dy][dz] = values_[index(i[0] + dx, i[1] + dy, i[2] + dz)];
    const auto lerp = [](double a, double b, double s) { return a + s * (b - a); };
    const double c00 = lerp(c[0][0][0], c[1][0][0], t[0]), c10 = lerp(c[0][1][0], c[1][1][0], t[0]);
    const double c01 = lerp(c[0][0][1], c[1][0][1], t[0]), c11 = lerp(c[0][1][1], c[1][1][1], t[0]);
    const double c0 = lerp(c00, c10, t[1]), c1 = lerp(c01, c11, t[1]);
    if (grad) {
      const auto dx = [&](int dy, int dz) { return c[1][dy][dz] - c[0][dy][dz]; };
      (*grad)(0) = lerp(lerp(dx(0, 0), dx(1, 0), t[1]), lerp(dx(0, 1), dx(1, 1), t[1]), t[2]) / h_;
      (*grad)(1) = lerp(c10 - c00, c11 - c01, t[2]) / h_;
      (*grad)(2) = (c1 - c0) / h_;
    }
    return lerp(c0, c1, t[2]);
  }

  double h_;
  Vector3 origin_;
  int n_[3] = {0, 0, 0};
  std::vector<double> values_;
  Eigen::AlignedBox3d box_;
};

}  // namespace codex
