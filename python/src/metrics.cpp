// codex.min_weight_metric / min_weight_metric_batch and codex.ferrari_canny / ferrari_canny_batch:
// the C++ metrics on NumPy arrays. The batch forms release the GIL and split the grasps over
// threads (codex::parallel_for_chunks); each worker owns one evaluator and one contact buffer, so
// after its first grasp nothing allocates.
#include "arrays.hpp"

#include <codex/grasp/min_weight.hpp>
#include <codex/parallel.hpp>
#ifdef CODEX_HAS_QHULL
#include <codex/grasp/ferrari_canny.hpp>
#endif

#include <pybind11/stl.h>

#include <optional>

namespace codex::python {
namespace {

FrictionModel friction_model(double mu, int edges, double torque_scale) {
  FrictionModel m;
  m.mu = mu;
  m.num_edges = edges;
  m.torque_scale = torque_scale;
  if (!(mu > 0 && std::isfinite(mu))) throw py::value_error("mu must be a positive number");
  if (edges < 3) throw py::value_error("edges must be >= 3 (got " + std::to_string(edges) + ")");
  if (!(torque_scale > 0 && std::isfinite(torque_scale)))
    throw py::value_error("torque_scale must be a positive number");
  return m;
}

// The grasps' arrays, checked against each other: positions and normals (and tangents, if given)
// of shape (n, 3) for one grasp or (b, n, 3) for a batch.
struct GraspArrays {
  DoubleArray positions, normals;
  std::optional<DoubleArray> tangents;
  py::ssize_t grasps = 1, contacts = 0;

  GraspArrays(const py::handle& p, const py::handle& n, const py::handle& t, bool batch) {
    const char* shape = batch ? "(b, n, 3)" : "(n, 3)";
    const auto check = [&](const py::handle& v, const char* name) {
      return batch ? real_array(v, name, {-1, -1, 3}, shape) : real_array(v, name, {-1, 3}, shape);
    };
    positions = check(p, "positions");
    normals = check(n, "normals");
    if (!t.is_none()) tangents = check(t, "tangents");
    const auto same = [&](const DoubleArray& a, const char* name) {
      for (py::ssize_t k = 0; k < a.ndim(); ++k)
        if (a.shape(k) != positions.shape(k))
          throw py::value_error(std::string(name) + " has shape " + shape_text(a) +
                                "; it must match positions, " + shape_text(positions));
    };
    same(normals, "normals");
    if (tangents) same(*tangents, "tangents");
    grasps = batch ? positions.shape(0) : 1;
    contacts = positions.shape(batch ? 1 : 0);
    if (contacts < 1) throw py::value_error("a grasp needs at least one contact (n >= 1)");
  }

  // Fills `out` (resized to n) with grasp g's contacts. Runs without the GIL: raw pointers only.
  void contacts_of(py::ssize_t g, std::vector<Contact>& out, const double* p, const double* n,
                   const double* t) const {
    out.resize(static_cast<std::size_t>(contacts));
    const py::ssize_t base = g * contacts * 3;
    for (py::ssize_t i = 0; i < contacts; ++i) {
      const py::ssize_t o = base + 3 * i;
      Contact& c = out[static_cast<std::size_t>(i)];
      c.p_object = Vector3(p[o], p[o + 1], p[o + 2]);
      c.n_object = Vector3(n[o], n[o + 1], n[o + 2]);
      if (t) c.tangent_object = Vector3(t[o], t[o + 1], t[o + 2]);
    }
  }
};

// Errors from a batch name the grasp; codex's own prefix is dropped.
[[noreturn]] void rethrow_for_grasp(py::ssize_t g, const Error& e) {
  std::string what = e.what();
  if (what.rfind("codex: ", 0) == 0) what.erase(0, 7);
  throw Error("grasp " + std::to_string(g) + ": " + what);
}

struct MinWeightResult {
  double l_star = 0, l_bar = 0;
  bool force_closure = false, full_rank = false;
  std::string status;
  int iterations = 0;
  py::object gradient_positions = py::none(), gradient_normals = py::none();
};

MinWeightResult min_weight_metric(const py::handle& positions, const py::handle& normals,
                                  double mu, int edges, const py::handle& tangents,
                                  double torque_scale, bool gradient) {
  const GraspArrays a(positions, normals, tangents, false);
  MinWeightMetric metric(friction_model(mu, edges, torque_scale));
  std::vector<Contact> contacts;
  a.contacts_of(0, contacts, a.positions.data(), a.normals.data(),
                a.tangents ? a.tangents->data() : nullptr);
  std::vector<ContactGradient> grads;
  const MinWeightSolution& s =
      gradient ? metric.evaluate_with_gradient(contacts, grads) : metric.evaluate(contacts);
  MinWeightResult r;
  r.l_star = s.l_star;
  r.l_bar = s.l_bar;
  r.force_closure = s.in_force_closure;
  r.full_rank = s.full_rank;
  r.status = to_string(s.status);
  r.iterations = s.iterations;
  if (gradient) {
    py::array_t<double> gp({a.contacts, py::ssize_t{3}}), gn({a.contacts, py::ssize_t{3}});
    auto p = gp.mutable_unchecked<2>();
    auto n = gn.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < a.contacts; ++i)
      for (int k = 0; k < 3; ++k) {
        p(i, k) = grads[static_cast<std::size_t>(i)].dl_dp(k);
        n(i, k) = grads[static_cast<std::size_t>(i)].dl_dn(k);
      }
    r.gradient_positions = gp;
    r.gradient_normals = gn;
  }
  return r;
}

py::dict min_weight_metric_batch(const py::handle& positions, const py::handle& normals,
                                 double mu, int edges, const py::handle& tangents,
                                 double torque_scale, bool gradient, int threads) {
  const GraspArrays a(positions, normals, tangents, true);
  const FrictionModel model = friction_model(mu, edges, torque_scale);
  if (threads < 0) throw py::value_error("threads must be >= 0 (0 = every core)");
  const py::ssize_t b = a.grasps, n = a.contacts;
  py::array_t<double> l_star(b), l_bar(b);
  py::array_t<bool> closure(b), rank(b);
  py::array_t<double> gp, gn;
  if (gradient) {
    gp = py::array_t<double>({b, n, py::ssize_t{3}});
    gn = py::array_t<double>({b, n, py::ssize_t{3}});
  }
  const double* p = a.positions.data();
  const double* nn = a.normals.data();
  const double* t = a.tangents ? a.tangents->data() : nullptr;
  double* ls = l_star.mutable_data();
  double* lb = l_bar.mutable_data();
  bool* fc = closure.mutable_data();
  bool* fr = rank.mutable_data();
  double* gpp = gradient ? gp.mutable_data() : nullptr;
  double* gnp = gradient ? gn.mutable_data() : nullptr;
  {
    py::gil_scoped_release release;
    parallel_for_chunks(static_cast<std::size_t>(b), threads,
                        [&](std::size_t begin, std::size_t end, int) {
                          MinWeightMetric metric(model);
                          std::vector<Contact> contacts;
                          std::vector<ContactGradient> grads;
                          for (std::size_t g = begin; g < end; ++g) {
                            const auto gi = static_cast<py::ssize_t>(g);
                            a.contacts_of(gi, contacts, p, nn, t);
                            try {
                              const MinWeightSolution& s =
                                  gradient ? metric.evaluate_with_gradient(contacts, grads)
                                           : metric.evaluate(contacts);
                              ls[g] = s.l_star;
                              lb[g] = s.l_bar;
                              fc[g] = s.in_force_closure;
                              fr[g] = s.full_rank;
                            } catch (const Error& e) {
                              rethrow_for_grasp(gi, e);
                            }
                            if (gradient)
                              for (py::ssize_t i = 0; i < n; ++i)
                                for (int k = 0; k < 3; ++k) {
                                  const py::ssize_t o = (gi * n + i) * 3 + k;
                                  gpp[o] = grads[static_cast<std::size_t>(i)].dl_dp(k);
                                  gnp[o] = grads[static_cast<std::size_t>(i)].dl_dn(k);
                                }
                          }
                        });
  }
  py::dict out;
  out["l_star"] = l_star;
  out["l_bar"] = l_bar;
  out["force_closure"] = closure;
  out["full_rank"] = rank;
  if (gradient) {
    out["gradient_positions"] = gp;
    out["gradient_normals"] = gn;
  }
  return out;
}

#ifdef CODEX_HAS_QHULL
const char* hull_status_name(HullStatus s) {
  switch (s) {
    case HullStatus::kOk:
      return "ok";
    case HullStatus::kDegenerate:
      return "degenerate";
    case HullStatus::kNotComputed:
      return "not_computed";
  }
  return "unknown";
}

py::dict ferrari_canny_result(const FerrariCannyResult& r) {
  py::dict d;
  d["epsilon"] = r.epsilon;
  d["force_closure"] = r.in_force_closure;
  d["status"] = hull_status_name(r.status);
  d["num_facets"] = r.num_facets;
  d["error"] = r.error;
  return d;
}

py::dict ferrari_canny(const py::handle& positions, const py::handle& normals, double mu, int edges,
                       const py::handle& tangents, double torque_scale) {
  const GraspArrays a(positions, normals, tangents, false);
  const FrictionModel model = friction_model(mu, edges, torque_scale);
  std::vector<Contact> contacts;
  a.contacts_of(0, contacts, a.positions.data(), a.normals.data(),
                a.tangents ? a.tangents->data() : nullptr);
  FerrariCannyResult r;
  {
    py::gil_scoped_release release;
    r = ferrari_canny_epsilon(contacts, model);
  }
  return ferrari_canny_result(r);
}

py::dict ferrari_canny_batch(const py::handle& positions, const py::handle& normals, double mu,
                             int edges, const py::handle& tangents, double torque_scale,
                             int threads) {
  const GraspArrays a(positions, normals, tangents, true);
  const FrictionModel model = friction_model(mu, edges, torque_scale);
  if (threads < 0) throw py::value_error("threads must be >= 0 (0 = every core)");
  const py::ssize_t b = a.grasps;
  py::array_t<double> epsilon(b);
  py::array_t<bool> closure(b);
  py::array_t<int> facets(b);
  std::vector<std::string> errors(static_cast<std::size_t>(b));
  const double* p = a.positions.data();
  const double* n = a.normals.data();
  const double* t = a.tangents ? a.tangents->data() : nullptr;
  double* eps = epsilon.mutable_data();
  bool* fc = closure.mutable_data();
  int* nf = facets.mutable_data();
  {
    py::gil_scoped_release release;
    parallel_for_chunks(static_cast<std::size_t>(b), threads,
                        [&](std::size_t begin, std::size_t end, int) {
                          std::vector<Contact> contacts;
                          for (std::size_t g = begin; g < end; ++g) {
                            const auto gi = static_cast<py::ssize_t>(g);
                            a.contacts_of(gi, contacts, p, n, t);
                            try {
                              const FerrariCannyResult r = ferrari_canny_epsilon(contacts, model);
                              eps[g] = r.epsilon;
                              fc[g] = r.in_force_closure;
                              nf[g] = r.num_facets;
                              errors[g] = r.error;
                            } catch (const Error& e) {
                              rethrow_for_grasp(gi, e);
                            }
                          }
                        });
  }
  py::dict out;
  out["epsilon"] = epsilon;
  out["force_closure"] = closure;
  out["num_facets"] = facets;
  out["errors"] = errors;
  return out;
}
#endif

}  // namespace

void bind_metrics(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<MinWeightResult>(m, "MinWeightResult",
                              "l* of one grasp (codex::MinWeightMetric): l_star, l_bar = n_columns "
                              "* l_star in [.., 1], force_closure (l* > 0 and the wrenches span "
                              "R^6), and dl*/dp, dl*/dn per contact when asked for")
      .def_readonly("l_star", &MinWeightResult::l_star)
      .def_readonly("l_bar", &MinWeightResult::l_bar)
      .def_readonly("force_closure", &MinWeightResult::force_closure)
      .def_readonly("full_rank", &MinWeightResult::full_rank)
      .def_readonly("status", &MinWeightResult::status)
      .def_readonly("iterations", &MinWeightResult::iterations)
      .def_readonly("gradient_positions", &MinWeightResult::gradient_positions)
      .def_readonly("gradient_normals", &MinWeightResult::gradient_normals)
      .def("__repr__", [](const MinWeightResult& r) {
        return "MinWeightResult(l_star=" + std::to_string(r.l_star) +
               ", l_bar=" + std::to_string(r.l_bar) +
               ", force_closure=" + (r.force_closure ? "True" : "False") + ", status='" +
               r.status + "')";
      });

  m.def("min_weight_metric", &min_weight_metric, "positions"_a, "normals"_a, "mu"_a = 0.5,
        "edges"_a = 4, "tangents"_a = py::none(), "torque_scale"_a = 1.0, "gradient"_a = true,
        R"(The min-weight force-closure metric l* of one grasp.

positions, normals: (n, 3) arrays, object frame, metres; normals are the inward unit surface
normals (pointing into the object), as in the C++ API. tangents: optional (n, 3), the direction
the first friction-pyramid edge leans towards. mu: Coulomb friction; edges: pyramid edges (>= 3).
Returns a MinWeightResult; with gradient=True (default) its gradient_positions and
gradient_normals are (n, 3) arrays of dl*/dp and dl*/dn (tangent to the unit sphere).)");

  m.def("min_weight_metric_batch", &min_weight_metric_batch, "positions"_a, "normals"_a,
        "mu"_a = 0.5, "edges"_a = 4, "tangents"_a = py::none(), "torque_scale"_a = 1.0,
        "gradient"_a = false, "threads"_a = 0,
        R"(l* of b grasps of n contacts each, on `threads` cores (0 = all), without the GIL.

positions, normals (and tangents): (b, n, 3) arrays. Returns a dict of arrays: l_star, l_bar (b,),
force_closure, full_rank (b,) booleans, and with gradient=True gradient_positions and
gradient_normals of shape (b, n, 3).)");

#ifdef CODEX_HAS_QHULL
  m.def("ferrari_canny", &ferrari_canny, "positions"_a, "normals"_a, "mu"_a = 0.5, "edges"_a = 4,
        "tangents"_a = py::none(), "torque_scale"_a = 1.0,
        R"(The Ferrari-Canny epsilon of one grasp (qhull): the radius of the largest origin-centred
ball inside the convex hull of the primitive wrenches, negative outside. Arguments as for
min_weight_metric. Returns a dict: epsilon, force_closure, status ('ok', 'degenerate',
'not_computed'), num_facets, error.)");
  m.def("ferrari_canny_batch", &ferrari_canny_batch, "positions"_a, "normals"_a, "mu"_a = 0.5,
        "edges"_a = 4, "tangents"_a = py::none(), "torque_scale"_a = 1.0, "threads"_a = 0,
        R"(Ferrari-Canny epsilon of b grasps ((b, n, 3) arrays) on `threads` cores without the GIL.
Returns a dict: epsilon (b,), force_closure (b,), num_facets (b,), errors (list of str).)");
  m.attr("has_ferrari_canny") = true;
#else
  m.attr("has_ferrari_canny") = false;
#endif
}

}  // namespace codex::python
