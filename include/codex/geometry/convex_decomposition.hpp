// An approximate convex decomposition of a solid given by its signed-distance field, for
// simulators that collide a mesh as the convex hull of its vertices (MuJoCo does): the solid is
// voxelised, the voxels are split recursively into clusters that fill their own bounding box well
// enough, and each cluster becomes one piece, the set of its surface points (the centres of its
// voxels near the surface, projected onto the surface along the gradient) and its interior voxel
// centres, whose convex hull the simulator takes.
//
// Why not HACD: Bullet's HACD (Debian libbullet-extras-dev) was measured on this project's test
// cup: 0.8 s for 384 triangles and 25 s for 1,024 (on 2 vCPUs), which rules it out for the
// 25k-triangle meshes users bring. This decomposition costs one field query per voxel and is
// independent of the triangle count.
//
// What it resolves: concavities wider than about two voxels (a cup's hollow, a handle's opening)
// stay outside every piece; the pieces bulge out of a concave surface by at most the chord of a
// cluster's curvature. The tests measure both on a cup.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/signed_distance.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <vector>

namespace codex {

struct ConvexDecompositionOptions {
  double voxel_m = 0;          // <= 0: the bounds' longest side / 40, at least 1.5 mm
  double min_fill = 0.7;       // a cluster filling this much of its bounding box is one piece
  int max_pieces = 48;         // splitting stops here (the worst-filled clusters are split first)
  int min_cluster_voxels = 8;  // smaller clusters are not split further
  int max_points_per_piece = 256;
};

struct ConvexPiece {
  std::vector<Vector3> points;  // the piece is their convex hull
  double fill = 0;              // the cluster's voxels over its bounding box's
};

template <SignedDistanceField F>
std::vector<ConvexPiece> convex_decomposition(const F& field, const Eigen::AlignedBox3d& bounds,
                                              const ConvexDecompositionOptions& o = {}) {
  if (bounds.isEmpty() || !bounds.sizes().allFinite())
    throw Error("convex_decomposition: the bounds must be a finite, non-empty box");
  if (!(o.min_fill > 0 && o.min_fill <= 1) || o.max_pieces < 1 || o.min_cluster_voxels < 1 ||
      o.max_points_per_piece < 4)
    throw Error("ConvexDecompositionOptions: min_fill must be in (0, 1], max_pieces and "
                "min_cluster_voxels >= 1, max_points_per_piece >= 4");
  const double h = o.voxel_m > 0 ? o.voxel_m : std::max(1.5e-3, bounds.sizes().maxCoeff() / 40.0);
  const Vector3 origin = bounds.min() - Vector3::Constant(h);
  std::array<int, 3> n{};
  for (int k = 0; k < 3; ++k) n[k] = static_cast<int>(std::ceil(bounds.sizes()(k) / h)) + 3;
  if (double(n[0]) * n[1] * n[2] > 2e7)
    throw Error("convex_decomposition: " + std::to_string(double(n[0]) * n[1] * n[2]) +
                " voxels is too many; use a coarser voxel_m");
  struct Voxel {
    std::array<int, 3> index;
    Vector3 point;  // the surface point (near the surface) or the centre (inside)
    bool surface;
  };
  std::vector<Voxel> voxels;
  // A voxel belongs to the solid when its centre is inside or within half a voxel of the surface,
  // so that walls thinner than a voxel are kept.
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        const Vector3 c = origin + h * Vector3(x + 0.5, y + 0.5, z + 0.5);
        const double d = field.distance(c);
        if (d > 0.5 * h) continue;
        const bool surface = d > -h;
        Vector3 p = c;
        if (surface) {
          const Vector3 g = field.gradient(c);
          if (g.allFinite() && g.norm() > 1e-9) p = c - d * g.normalized();
        }
        voxels.push_back({{x, y, z}, p, surface});
      }
  if (voxels.empty())
    throw Error("convex_decomposition: no voxel of " + detail::format_value(h) +
                " m lies in the solid (is the field negative inside?)");

  struct Cluster {
    std::vector<int> members;
    std::array<int, 3> lo, hi;
    double fill = 0;
    double badness() const { return (1.0 - fill) * static_cast<double>(members.size()); }
  };
  const auto make = [&](std::vector<int> members) {
    Cluster c;
    c.lo = {1 << 30, 1 << 30, 1 << 30};
    c.hi = {-1, -1, -1};
    for (int m : members)
      for (int k = 0; k < 3; ++k) {
        c.lo[k] = std::min(c.lo[k], voxels[static_cast<std::size_t>(m)].index[k]);
        c.hi[k] = std::max(c.hi[k], voxels[static_cast<std::size_t>(m)].index[k]);
      }
    double box = 1;
    for (int k = 0; k < 3; ++k) box *= c.hi[k] - c.lo[k] + 1;
    c.fill = static_cast<double>(members.size()) / box;
    c.members = std::move(members);
    return c;
  };
  const auto splittable = [&](const Cluster& c) {
    return c.fill < o.min_fill && static_cast<int>(c.members.size()) >= 2 * o.min_cluster_voxels;
  };
  std::vector<int> all(voxels.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<Cluster> done;
  const auto worse = [](const Cluster& a, const Cluster& b) { return a.badness() < b.badness(); };
  std::priority_queue<Cluster, std::vector<Cluster>, decltype(worse)> open(worse);
  open.push(make(std::move(all)));
  while (!open.empty()) {
    Cluster c = open.top();
    open.pop();
    if (!splittable(c) || static_cast<int>(done.size() + open.size()) + 2 > o.max_pieces) {
      done.push_back(std::move(c));
      continue;
    }
    // Split across the longest side of the cluster's box, at its middle.
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (c.hi[k] - c.lo[k] > c.hi[axis] - c.lo[axis]) axis = k;
    const int cut = (c.lo[axis] + c.hi[axis] + 1) / 2;
    std::vector<int> below, above;
    for (int m : c.members)
      (voxels[static_cast<std::size_t>(m)].index[axis] < cut ? below : above).push_back(m);
    if (below.empty() || above.empty()) {
      done.push_back(std::move(c));
      continue;
    }
    open.push(make(std::move(below)));
    open.push(make(std::move(above)));
  }

  std::vector<ConvexPiece> pieces;
  for (const auto& c : done) {
    ConvexPiece piece;
    piece.fill = c.fill;
    std::vector<int> surface;
    for (int m : c.members)
      if (voxels[static_cast<std::size_t>(m)].surface) surface.push_back(m);
    const std::vector<int>& source = surface.size() >= 4 ? surface : c.members;
    // An even subsample when there are more points than a piece may have.
    const std::size_t count = std::min<std::size_t>(source.size(), o.max_points_per_piece);
    for (std::size_t i = 0; i < count; ++i)
      piece.points.push_back(
          voxels[static_cast<std::size_t>(source[i * source.size() / count])].point);
    if (piece.points.size() >= 4) pieces.push_back(std::move(piece));
  }
  if (pieces.empty()) throw Error("convex_decomposition: every cluster has fewer than 4 points");
  return pieces;
}

}  // namespace codex
