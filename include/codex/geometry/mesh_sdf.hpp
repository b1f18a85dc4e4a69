// Signed distance to a triangle mesh, exact to the mesh in magnitude, and a precomputed grid version.
//
// MeshSdf: the unsigned distance is the distance to the closest point over all triangles, found
// with an axis-aligned bounding-volume hierarchy. The sign (negative inside) comes from one of two
// methods, reported by sign_method():
//  - kPseudonormal: the angle-weighted pseudonormal of the closest feature (face, edge or vertex;
//    Baerentzen & Aanaes 2005). Exact and cheap, but only for a closed, consistently oriented mesh
//    that does not intersect itself.
//  - kWindingNumber: inside where the generalized winding number |w(p)| >= 1/2 (Jacobson et al.
//    2013), evaluated hierarchically as in Barill et al. 2018 ("Fast winding numbers for soups and
//    clouds"): a BVH node seen from farther than kWindingFarRatio times its radius contributes its
//    dipole expansion to second order, nearer triangles their exact solid angle (Van Oosterom &
//    Strackee 1983). This gives a robust sign for open meshes (a scan with holes, a cup modelled
//    as one surface: the cup is filled where its surface mostly surrounds the point), for
//    non-manifold meshes and for overlapping parts (inside any part is inside). Taking |w| makes
//    the sign independent of which way an open surface is wound. Near a hole's rim the sign
//    changes where |w| crosses 1/2, off the surface, so there the field jumps by twice the
//    distance to the rim: that is the price of a sign for a surface that has no inside.
// MeshSign::kAuto (the default) uses the pseudonormal when the mesh is one closed, consistently
// oriented component (reversing every face first if it is inside out, which info() reports), and
// the winding number otherwise: several components may overlap, and the edge test cannot see that.
// Asking for kPseudonormal on a mesh that does not allow it is refused with the reason (the first
// open or inconsistent edge, or the inside-out volume with the fix). Zero-area triangles are
// refused in every mode (repair_mesh drops them). A mesh that intersects itself as one closed
// component needs kWindingNumber explicitly. The gradient is (p - closest) / distance, signed;
// the Hessian is the central difference of the gradient (finite_difference_hessian).
//
// GridSdf: MeshSdf (or any field) sampled on a regular grid of spacing h over the bounds plus
// padding, trilinearly interpolated. Inside the grid |grid(p) - sdf(p)| <= sqrt(3) h: the
// interpolant is a convex combination of corner values and the SDF is 1-Lipschitz, so each corner
// value is within |corner - p| <= sqrt(3) h of sdf(p). (In practice the error is far smaller away
// from edges; the tests measure it. Across the sign jump near an open mesh's rim the field is not
// 1-Lipschitz and the bound does not hold there.) Outside the grid the value is the clamped
// point's plus the distance to the grid box. The samples are computed on `threads` threads.
#pragma once

#include <codex/geometry/signed_distance.hpp>
#include <codex/geometry/triangle_mesh.hpp>
#include <codex/parallel.hpp>

#include <algorithm>
#include <array>
#include <numbers>
#include <numeric>
#include <unordered_map>

namespace codex {

enum class MeshSign { kAuto, kPseudonormal, kWindingNumber };

inline const char* to_string(MeshSign s) {
  switch (s) {
    case MeshSign::kAuto: return "auto";
    case MeshSign::kPseudonormal: return "pseudonormal";
    case MeshSign::kWindingNumber: return "winding number";
  }
  return "?";
}

// What MeshSdf found out about its mesh and how it signs the distance.
struct MeshSdfInfo {
  MeshSign sign_method = MeshSign::kPseudonormal;  // never kAuto
  bool closed_and_consistent = false;  // every edge used once each way
  int components = 0;                  // connected through shared vertices
  bool reversed = false;               // kAuto turned an inside-out closed mesh the right way
  std::string why_not_pseudonormal;    // empty when the pseudonormal sign applies
};

// Generalized winding number of a closed, open or self-intersecting triangle soup; see MeshSdf.
// Nodes farther than this many radii use the far-field expansion (Barill et al. use 2).
inline constexpr double kWindingFarRatio = 2.0;

class MeshSdf {
 public:
  explicit MeshSdf(TriangleMesh mesh, const std::string& source = "mesh",
                   MeshSign sign = MeshSign::kAuto)
      : mesh_(std::move(mesh)) {
    mesh_.validate(source);
    if (mesh_.triangles.empty()) throw Error(source + ": no triangles");
    analyse(source);
    choose_sign(source, sign);
    build_normals();
    build_bvh();
    if (info_.sign_method == MeshSign::kWindingNumber) build_winding();
  }

  const TriangleMesh& mesh() const { return mesh_; }
  const MeshSdfInfo& info() const { return info_; }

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

  // Generalized winding number at p, hierarchical (see the file comment): about 1 inside a closed
  // mesh wound counter-clockwise from outside, 0 outside, fractional near an open mesh's holes.
  double winding_number(const Vector3& p) const {
    if (winding_.empty()) return winding_number_exact(p);
    double w = 0;
    std::array<int, 128> stack;
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const int index = stack[--top];
      const Node& node = nodes_[static_cast<std::size_t>(index)];
      const Dipole& d = winding_[static_cast<std::size_t>(index)];
      const Vector3 x = d.center - p;
      const double r2 = x.squaredNorm();
      if (r2 > kWindingFarRatio * kWindingFarRatio * d.radius * d.radius) {
        w += far_field(d, x, r2);
        continue;
      }
      if (node.count > 0) {
        for (int k = 0; k < node.count; ++k)
          w += triangle_solid_angle(p, order_[static_cast<std::size_t>(node.first + k)]);
        continue;
      }
      if (top + 2 > static_cast<int>(stack.size()))
        throw Error("MeshSdf: BVH deeper than its traversal stack");
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
    return w;
  }

  // The same sum over every triangle's exact solid angle, O(triangles): the reference the
  // hierarchical evaluation is tested against.
  double winding_number_exact(const Vector3& p) const {
    double w = 0;
    for (std::size_t t = 0; t < mesh_.triangles.size(); ++t)
      w += triangle_solid_angle(p, static_cast<int>(t));
    return w;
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
  // A node's triangles as one expansion around their area-weighted centre c (Barill et al. 2018,
  // section 3.2): with y = x - c over the triangles' surface and n their unit normals,
  //   area_normal = int n dA,  moment_ij = int n_i y_j dA,  second_k_ij = int n_i y_j y_k dA,
  // and the radius of a ball around c holding the node's box.
  struct Dipole {
    Vector3 center = Vector3::Zero(), area_normal = Vector3::Zero();
    Matrix3 moment = Matrix3::Zero();
    std::array<Matrix3, 3> second{Matrix3::Zero(), Matrix3::Zero(), Matrix3::Zero()};
    double area = 0, radius = 0;
  };

  // The node's winding number at p, x = c - p: the integral of n . K(x + y) dA with
  // K(x) = x / (4 pi |x|^3) expanded to second order in y:
  //   K_i(x + y) ~ K_i + dK_i/dx_j y_j + 1/2 d2K_i/dx_j dx_k y_j y_k, where
  //   4 pi dK_i/dx_j = delta_ij / r^3 - 3 x_i x_j / r^5,
  //   4 pi d2K_i/dx_j dx_k = -3 (delta_ij x_k + delta_ik x_j + delta_jk x_i) / r^5
  //                          + 15 x_i x_j x_k / r^7.
  static double far_field(const Dipole& d, const Vector3& x, double r2) {
    const double r = std::sqrt(r2), inv3 = 1.0 / (r2 * r), inv5 = inv3 / r2, inv7 = inv5 / r2;
    const double order0 = d.area_normal.dot(x) * inv3;
    const double order1 = d.moment.trace() * inv3 - 3.0 * x.dot(d.moment * x) * inv5;
    // Contractions of C_ijk = second[k](i, j), symmetric in j and k.
    double c_iik_xk = 0, c_ijj_xi = 0, c_xxx = 0;
    for (int k = 0; k < 3; ++k) {
      const Matrix3& ck = d.second[static_cast<std::size_t>(k)];
      c_iik_xk += ck.trace() * x(k);                  // sum_i C_iik x_k
      c_ijj_xi += x.dot(ck.col(k));                   // sum_i C_ikk x_i
      c_xxx += x.dot(ck * x) * x(k);                  // sum C_ijk x_i x_j x_k
    }
    const double order2 = 0.5 * (-3.0 * (2.0 * c_iik_xk + c_ijj_xi) * inv5 + 15.0 * c_xxx * inv7);
    return (order0 + order1 + order2) / (4 * std::numbers::pi);
  }

  double sign(const Vector3& p, const Closest& c) const {
    if (info_.sign_method == MeshSign::kWindingNumber)
      return std::abs(winding_number(p)) >= 0.5 ? -1.0 : 1.0;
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

  const Vector3& vertex(const Eigen::Vector3i& f, int k) const {
    return mesh_.vertices[static_cast<std::size_t>(f(k))];
  }

  // Refuses zero-area triangles; finds whether the mesh is closed and consistently oriented, its
  // components and the sign of its enclosed volume.
  void analyse(const std::string& source) {
    std::unordered_map<std::uint64_t, std::array<int, 2>> edge_use;  // (a<b uses, a>b uses)
    std::vector<int> parent(mesh_.vertices.size());
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](int v) {
      while (parent[static_cast<std::size_t>(v)] != v)
        v = parent[static_cast<std::size_t>(v)] =
            parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
      return v;
    };
    for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
      const auto& f = mesh_.triangles[t];
      const Vector3 &a = vertex(f, 0), &b = vertex(f, 1), &c = vertex(f, 2);
      const double scale = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), 1e-300});
      if (!((b - a).cross(c - a).norm() > 1e-12 * scale))
        throw Error(source + ": triangle " + std::to_string(t) +
                    " has zero area (degenerate); repair_mesh drops such faces");
      for (int k = 0; k < 3; ++k) {
        const int i = f(k), j = f((k + 1) % 3);
        edge_use[edge_key(i, j)][i < j ? 0 : 1] += 1;
        parent[static_cast<std::size_t>(find(i))] = find(j);
      }
    }
    std::vector<char> used(mesh_.vertices.size(), 0);
    for (const auto& f : mesh_.triangles)
      for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(f(k))] = 1;
    info_.components = 0;
    for (std::size_t v = 0; v < parent.size(); ++v)
      if (used[v] && find(static_cast<int>(v)) == static_cast<int>(v)) ++info_.components;
    info_.closed_and_consistent = true;
    // The first bad edge in vertex order, so that the message does not depend on hashing.
    std::uint64_t worst = std::numeric_limits<std::uint64_t>::max();
    std::array<int, 2> worst_use{};
    for (const auto& [key, use] : edge_use)
      if ((use[0] != 1 || use[1] != 1) && key < worst) worst = key, worst_use = use;
    if (worst != std::numeric_limits<std::uint64_t>::max()) {
      info_.closed_and_consistent = false;
      const int lo = static_cast<int>(worst >> 32), hi = static_cast<int>(worst & 0xffffffffu);
      info_.why_not_pseudonormal =
          source + ": mesh is not closed and consistently oriented: edge (" + std::to_string(lo) +
          ", " + std::to_string(hi) + ") is used " + std::to_string(worst_use[0]) + " time(s) as " +
          std::to_string(lo) + "->" + std::to_string(hi) + " and " + std::to_string(worst_use[1]) +
          " time(s) the other way (needs 1 and 1)";
    }
    six_volume_ = 0;
    for (const auto& f : mesh_.triangles)
      six_volume_ += vertex(f, 0).dot(vertex(f, 1).cross(vertex(f, 2)));
  }

  void choose_sign(const std::string& source, MeshSign wanted) {
    const bool inside_out = info_.closed_and_consistent && six_volume_ < 0;
    const std::string inside_out_message =
        source + ": mesh is inside out: its faces wind clockwise seen from outside (enclosed "
                 "volume " + detail::format_value(six_volume_ / 6) +
        " m^3 is negative); reverse every face's vertex order";
    if (wanted == MeshSign::kWindingNumber) {
      info_.sign_method = MeshSign::kWindingNumber;
      if (info_.why_not_pseudonormal.empty() && inside_out)
        info_.why_not_pseudonormal = inside_out_message;
      return;
    }
    if (wanted == MeshSign::kPseudonormal) {
      if (!info_.closed_and_consistent) throw Error(info_.why_not_pseudonormal);
      // A closed, consistently oriented mesh encloses a volume whose sign says which way its faces
      // wind: negative when they wind clockwise seen from outside (normals pointing in), which
      // would turn the whole field's sign around; refused with the fix named.
      if (inside_out) throw Error(inside_out_message);
      info_.sign_method = MeshSign::kPseudonormal;
      return;
    }
    if (info_.closed_and_consistent && info_.components == 1) {
      if (inside_out) {
        for (auto& f : mesh_.triangles) std::swap(f(1), f(2));
        six_volume_ = -six_volume_;
        info_.reversed = true;
      }
      info_.sign_method = MeshSign::kPseudonormal;
      return;
    }
    info_.sign_method = MeshSign::kWindingNumber;
    if (info_.why_not_pseudonormal.empty())
      info_.why_not_pseudonormal =
          source + ": " + std::to_string(info_.components) +
          " closed components, which may overlap; the pseudonormal sign is wrong inside an "
          "overlap";
  }

  void build_normals() {
    const std::size_t nt = mesh_.triangles.size();
    face_normal_.resize(nt);
    vertex_normal_.assign(mesh_.vertices.size(), Vector3::Zero());
    for (std::size_t t = 0; t < nt; ++t) {
      const auto& f = mesh_.triangles[t];
      face_normal_[t] = (vertex(f, 1) - vertex(f, 0)).cross(vertex(f, 2) - vertex(f, 0)).normalized();
      for (int k = 0; k < 3; ++k) {
        // Angle-weighted vertex pseudonormal.
        const Vector3& v = vertex(f, k);
        const Vector3 e1 = (vertex(f, (k + 1) % 3) - v).normalized();
        const Vector3 e2 = (vertex(f, (k + 2) % 3) - v).normalized();
        vertex_normal_[static_cast<std::size_t>(f(k))] +=
            std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)) * face_normal_[t];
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
      centroid_[t] = (vertex(f, 0) + vertex(f, 1) + vertex(f, 2)) / 3.0;
    }
    nodes_.reserve(nt + 1);
    build_node(0, static_cast<int>(nt));
  }

  int build_node(int first, int count) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Eigen::AlignedBox3d box, centroids;
    for (int k = 0; k < count; ++k) {
      const int t = order_[static_cast<std::size_t>(first + k)];
      for (int v = 0; v < 3; ++v) box.extend(vertex(mesh_.triangles[static_cast<std::size_t>(t)], v));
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

  // Children come after their parent in nodes_, so one backward pass combines them bottom up.
  void build_winding() {
    winding_.assign(nodes_.size(), Dipole{});
    for (std::size_t i = nodes_.size(); i-- > 0;) {
      const Node& node = nodes_[i];
      Dipole& d = winding_[i];
      if (node.count > 0) {
        Vector3 weighted = Vector3::Zero();
        for (int k = 0; k < node.count; ++k) {
          const int t = order_[static_cast<std::size_t>(node.first + k)];
          const auto& f = mesh_.triangles[static_cast<std::size_t>(t)];
          const Vector3 an = 0.5 * (vertex(f, 1) - vertex(f, 0)).cross(vertex(f, 2) - vertex(f, 0));
          const double a = an.norm();
          d.area += a;
          d.area_normal += an;
          weighted += a * centroid_[static_cast<std::size_t>(t)];
        }
        d.center = d.area > 0 ? Vector3(weighted / d.area) : node.box.center();
        for (int k = 0; k < node.count; ++k) {
          const int t = order_[static_cast<std::size_t>(node.first + k)];
          const auto& f = mesh_.triangles[static_cast<std::size_t>(t)];
          const Vector3 an = 0.5 * (vertex(f, 1) - vertex(f, 0)).cross(vertex(f, 2) - vertex(f, 0));
          const Vector3 y0 = vertex(f, 0) - d.center, y1 = vertex(f, 1) - d.center,
                        y2 = vertex(f, 2) - d.center, sum = y0 + y1 + y2;
          d.moment += an * (sum / 3.0).transpose();
          // int y y^T dA over a triangle = a / 12 (sum_k y_k y_k^T + s s^T), s = sum_k y_k.
          const Matrix3 yy = (y0 * y0.transpose() + y1 * y1.transpose() + y2 * y2.transpose() +
                              sum * sum.transpose()) / 12.0;
          for (int c = 0; c < 3; ++c)
            d.second[static_cast<std::size_t>(c)] += an * yy.row(c);  // (i, j) = n_i yy_jc
        }
      } else {
        const Dipole& l = winding_[static_cast<std::size_t>(node.left)];
        const Dipole& r = winding_[static_cast<std::size_t>(node.right)];
        d.area = l.area + r.area;
        d.area_normal = l.area_normal + r.area_normal;
        d.center = d.area > 0 ? Vector3((l.area * l.center + r.area * r.center) / d.area)
                              : node.box.center();
        // Moving a child's expansion from its centre to ours: y = y' + delta.
        for (const Dipole* child : {&l, &r}) {
          const Vector3 delta = child->center - d.center;
          d.moment += child->moment + child->area_normal * delta.transpose();
          for (int k = 0; k < 3; ++k)
            d.second[static_cast<std::size_t>(k)] +=
                child->second[static_cast<std::size_t>(k)] + child->moment * delta(k) +
                child->moment.col(k) * delta.transpose() +
                child->area_normal * delta.transpose() * delta(k);
        }
      }
      for (int corner = 0; corner < 8; ++corner)
        d.radius = std::max(d.radius,
                            (node.box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)) -
                             d.center).norm());
    }
  }

  // Solid angle of triangle t seen from p over 4 pi (Van Oosterom & Strackee 1983).
  double triangle_solid_angle(const Vector3& p, int t) const {
    const auto& f = mesh_.triangles[static_cast<std::size_t>(t)];
    const Vector3 a = vertex(f, 0) - p, b = vertex(f, 1) - p, c = vertex(f, 2) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double det = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    return std::atan2(det, den) / (2 * std::numbers::pi);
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
  MeshSdfInfo info_;
  double six_volume_ = 0;
  std::vector<Vector3> face_normal_, vertex_normal_, centroid_;
  std::unordered_map<std::uint64_t, Vector3> edge_normal_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
  std::vector<Dipole> winding_;  // per node, kWindingNumber only
};

class GridSdf {
 public:
  // Samples `field` on a grid of the given spacing covering `bounds` grown by `padding` (metres),
  // on `threads` threads, 0 for all cores (field.distance must be safe to call concurrently, as
  // MeshSdf's is).
  template <SignedDistanceField F>
  GridSdf(const F& field, const Eigen::AlignedBox3d& bounds, double spacing, double padding,
          int threads = 1)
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
    if (threads < 0)
      detail::throw_bad_argument("GridSdf threads", std::to_string(threads),
                                 "must be >= 0 (0: all cores)");
    if (threads == 0) threads = default_thread_count();
    values_.resize(static_cast<std::size_t>(cells));
    const auto slab = [&](int worker, int workers) {
      for (int z = worker; z < n_[2]; z += workers)
        for (int y = 0; y < n_[1]; ++y)
          for (int x = 0; x < n_[0]; ++x)
            values_[index(x, y, z)] = field.distance(origin_ + h_ * Vector3(x, y, z));
    };
    // Interleaved slabs balance objects whose cost varies along z.
    const int workers = std::min(threads, n_[2]);
    parallel_for_chunks(static_cast<std::size_t>(workers), workers,
                        [&](std::size_t begin, std::size_t end, int) {
                          for (std::size_t w = begin; w < end; ++w) slab(static_cast<int>(w), workers);
                        });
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
