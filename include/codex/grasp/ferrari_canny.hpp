// The Ferrari–Canny epsilon metric over the L1 grasp wrench space: the radius of the largest
// origin-centred ball inside conv{primitive wrenches}, computed from a 6-D convex hull with qhull's
// reentrant library (libqhull_r). Available when compiled with CODEX_HAS_QHULL (link codex::qhull).
//
// epsilon = min over hull facets of the origin's distance to the facet plane, signed: positive when
// the origin is strictly inside the hull (force closure), negative when it is outside. A hull that
// is not full-dimensional (fewer than 7 affinely independent wrenches, coplanar contacts, ...)
// gives 0 with status kDegenerate. Any other qhull failure (a precision error on thousands of
// nearly coincident wrenches, out of memory) is status kNotComputed with epsilon NaN and qhull's
// reason: never a 0 that reads like "not in force closure". The hull's cost grows steeply with the
// number of wrenches, so more than FerrariCannyOptions::max_wrenches is refused (codex::Error). Torques are divided by FrictionModel::torque_scale before the hull is built; unlike l*,
// epsilon depends on that choice (GraspIt! uses the object's largest radius).
//
// Thread-safe: every call owns its qhull state; nothing is shared between calls.
#pragma once

#ifndef CODEX_HAS_QHULL
#error "codex/grasp/ferrari_canny.hpp needs qhull: link codex::qhull (Debian package libqhull-dev)"
#endif

#include <codex/grasp/wrench_matrix.hpp>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace codex {

enum class HullStatus {
  kOk,           // epsilon is the signed distance described above
  kDegenerate,   // the wrenches do not span a 6-D hull: epsilon = 0
  kNotComputed,  // qhull failed for another reason (see `error`): epsilon is NaN
};

struct FerrariCannyResult {
  HullStatus status = HullStatus::kDegenerate;
  double epsilon = 0.0;
  bool in_force_closure = false;  // epsilon > 0
  int num_facets = 0;  // facets of the hull; a merged (non-simplicial) facet counts once
  std::string error;  // why, when status is kNotComputed
};

// The options ferrari_canny_epsilon gives qhull: its defaults for 6-D input (exact pre-merges, Qx)
// plus Q5 (no outer planes, which only the output of merged facets' extents uses). Every facet
// qhull keeps, merged or not, has its own hyperplane, and epsilon reads only those: triangulating
// (Qt) would split merged facets into simplices on the same planes, the same epsilon for 1.5x the
// time (565 vs 385 us on the benchmark's 4 x 4 grasps with Q5; benchmarks/README.md). Joggling
// (QJ) or no merging (Q0) would change epsilon and is not used.
inline constexpr char kFerrariCannyQhullOptions[] = "qhull Q5";

struct FerrariCannyOptions {
  // More wrenches than this are refused: 4 contacts x 8 edges = 32 is typical; 4,000 (1,000
  // contacts x 4 edges) makes qhull run for minutes at gigabytes.
  Eigen::Index max_wrenches = 2048;
};

namespace detail {
// qhull insists on an error stream; its messages for degenerate input are expected and not shown.
inline FILE* qhull_null_stream() {
  thread_local std::unique_ptr<FILE, int (*)(FILE*)> stream(std::fopen("/dev/null", "w"),
                                                            &std::fclose);
  return stream.get();
}
}  // namespace detail

// Epsilon of the hull of W's columns (6 x m wrenches).
inline FerrariCannyResult ferrari_canny_epsilon(const Eigen::Ref<const WrenchMatrix>& W,
                                                const FerrariCannyOptions& options = {}) {
  const Eigen::Index m = W.cols();
  if (m < 1) detail::throw_bad_argument("W", "(6 x 0)", "must have at least one column");
  if (m > options.max_wrenches)
    detail::throw_bad_argument(
        "W", "(6 x " + std::to_string(m) + ")",
        "has more wrenches than FerrariCannyOptions::max_wrenches = " +
            std::to_string(options.max_wrenches) +
            " (the 6-D hull's cost grows steeply; use fewer contacts or friction-cone edges)");
  detail::require_finite("W", W);
  FerrariCannyResult result;
  if (m < 7) return result;  // a 6-D simplex needs 7 points

  std::vector<coordT> points(static_cast<std::size_t>(6 * m));
  Eigen::Map<Eigen::Matrix<coordT, 6, Eigen::Dynamic>>(points.data(), 6, m) = W;

  auto qh = std::make_unique<qhT>();
  FILE* err = detail::qhull_null_stream();
  qh_zero(qh.get(), err);
  char command[sizeof(kFerrariCannyQhullOptions)];
  std::memcpy(command, kFerrariCannyQhullOptions, sizeof(command));  // qhull wants it writable
  const int exitcode =
      qh_new_qhull(qh.get(), 6, static_cast<int>(m), points.data(), False, command, nullptr, err);
  if (exitcode == 0) {
    double eps = std::numeric_limits<double>::infinity();
    int facets = 0;
    for (facetT* facet = qh->facet_list; facet && facet->next; facet = facet->next) {
      // Facet planes satisfy normal'x + offset <= 0 inside, with unit outward normals.
      eps = std::min(eps, -static_cast<double>(facet->offset));
      ++facets;
    }
    if (facets > 0) {
      result.status = HullStatus::kOk;
      result.epsilon = eps;
      result.num_facets = facets;
      result.in_force_closure = eps > 0.0;
    }
  }
  else if (exitcode != qh_ERRsingular) {
    result.status = HullStatus::kNotComputed;
    result.epsilon = std::numeric_limits<double>::quiet_NaN();
    static constexpr const char* kReasons[] = {
        "no error",        "input inconsistency", "singular input",  "precision error",
        "out of memory",   "internal error",      "other error",     "topology error",
        "wide facet error", "debug exit"};
    result.error = "qhull failed with exit code " + std::to_string(exitcode) +
                   (exitcode >= 0 && exitcode <= 9
                        ? std::string(" (") + kReasons[exitcode] + ")"
                        : std::string()) +
                   " on " + std::to_string(m) + " wrenches";
  }
  qh_freeqhull(qh.get(), !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh.get(), &curlong, &totlong);
  return result;
}

inline FerrariCannyResult ferrari_canny_epsilon(std::span<const Contact> contacts,
                                                const FrictionModel& model,
                                                const FerrariCannyOptions& options = {}) {
  if (static_cast<Eigen::Index>(contacts.size()) * model.num_edges > options.max_wrenches)
    detail::throw_bad_argument(
        "contacts", std::to_string(contacts.size()) + " contacts x " +
                        std::to_string(model.num_edges) + " edges",
        "give more wrenches than FerrariCannyOptions::max_wrenches = " +
            std::to_string(options.max_wrenches));
  return ferrari_canny_epsilon(primitive_wrench_matrix(contacts, model), options);
}

}  // namespace codex
