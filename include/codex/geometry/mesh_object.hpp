// A triangle mesh made ready to grasp: repaired (mesh_repair.hpp), signed exactly (MeshSdf: the
// pseudonormal for one closed component, the generalized winding number otherwise) and, when it
// has many triangles, sampled into a GridSdf for the solver, whose queries then cost as much as a
// primitive's instead of a BVH walk. The synthesizer solves on the grid and checks and reports
// every candidate on the exact field (FunctionalGraspSynthesizer's `exact` argument).
//
//   MeshObject object(load_mesh_file("drill.glb").mesh, "drill.glb");
//   object.visit([&](const auto& field, const Eigen::AlignedBox3d& bounds, const MeshSdf* exact) {
//     FunctionalGraspSynthesizer<std::decay_t<decltype(field)>, LeapHand, MeshSdf> synth(
//         hand, field, bounds, actuation, options, exact);
//     ...
//   });
#pragma once

#include <codex/geometry/mesh_repair.hpp>
#include <codex/geometry/mesh_sdf.hpp>

#include <memory>
#include <optional>
#include <string>

namespace codex {

struct MeshObjectOptions {
  bool repair = true;  // weld seams, drop degenerate and duplicate faces, orient (mesh_repair.hpp)
  MeshRepairOptions repair_options;
  MeshSign sign = MeshSign::kAuto;
  // Meshes with more triangles than this get a GridSdf for the solver; 0 always, < 0 never.
  int grid_above_triangles = 1000;
  double grid_spacing_m = 0.003;  // 3 mm: under 0.1 mm interpolation error on 2 cm curvature
  double grid_padding_m = 0.02;   // beyond the bounds; outside, the grid adds the distance to it
  int threads = 0;                // for sampling the grid; 0: all cores
};

class MeshObject {
 public:
  MeshObject(TriangleMesh mesh, const std::string& source, const MeshObjectOptions& options = {}) {
    mesh.validate(source);
    if (options.repair) {
      repair_ = repair_mesh(mesh, options.repair_options);
      if (mesh.triangles.empty())
        throw Error(source + ": every face is degenerate (" + repair_.summary() + ")");
    }
    triangles_ = static_cast<int>(mesh.triangles.size());
    bounds_ = mesh.bounds();
    exact_ = std::make_unique<MeshSdf>(std::move(mesh), source, options.sign);
    if (options.grid_above_triangles >= 0 && triangles_ > options.grid_above_triangles) {
      detail::require_positive("MeshObjectOptions::grid_spacing_m", options.grid_spacing_m);
      grid_.emplace(*exact_, bounds_, options.grid_spacing_m, options.grid_padding_m,
                    options.threads);
    }
  }

  const MeshSdf& exact() const { return *exact_; }
  const GridSdf* grid() const { return grid_ ? &*grid_ : nullptr; }
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }
  const MeshRepairReport& repair() const { return repair_; }  // all zero when repair is off
  int triangles() const { return triangles_; }

  // visitor(field, bounds, exact): the grid with the exact MeshSdf to check against, or the exact
  // MeshSdf with nullptr.
  template <typename Visitor>
  decltype(auto) visit(Visitor&& visitor) const {
    if (grid_) return visitor(*grid_, bounds_, static_cast<const MeshSdf*>(exact_.get()));
    return visitor(*exact_, bounds_, static_cast<const MeshSdf*>(nullptr));
  }

 private:
  MeshRepairReport repair_;
  int triangles_ = 0;
  Eigen::AlignedBox3d bounds_;
  std::unique_ptr<MeshSdf> exact_;  // stable address: the grid's sampler and callers point at it
  std::optional<GridSdf> grid_;
};

}  // namespace codex
