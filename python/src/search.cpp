// codex.cross_entropy_search: Algorithm 1 of CoDex (codex/cem/search.hpp) with Gaussian CEM on
// SE(3) or R^n and a Python callable as the scorer: poses reach it as 4x4 arrays, points of R^n
// as (n,) arrays. A score that is None, NaN or raises is recorded as a failure with its reason and
// never chosen; KeyboardInterrupt stops the search and is raised again.
#include "arrays.hpp"

#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/search.hpp>

#include <pybind11/stl.h>

namespace codex::python {
namespace {

// A Gaussian search distribution on a space: its mean (the anchor, scored first), covariance in
// the tangent space and the CEM settings.
struct SearchSpaceSpec {
  bool se3 = true;
  Pose mean_pose = Pose::Identity();
  Eigen::VectorXd mean_vector;
  Eigen::MatrixXd covariance;
  CemOptions cem;
};

Eigen::MatrixXd covariance_from(const py::handle& std_or_cov, int n, const char* name) {
  const py::array a = py::array::ensure(std_or_cov);
  if (a && a.ndim() == 2) {
    const DoubleArray c = real_array(std_or_cov, name, {n, n}, n == 6 ? "(6, 6)" : "(n, n)");
    Eigen::MatrixXd out(n, n);
    const auto v = c.unchecked<2>();
    for (int r = 0; r < n; ++r)
      for (int k = 0; k < n; ++k) out(r, k) = v(r, k);
    return out;
  }
  const DoubleArray s = real_array(std_or_cov, name, {n}, n == 6 ? "(6,) or (6, 6)" : "(n,) or (n, n)");
  Eigen::VectorXd d(n);
  for (int k = 0; k < n; ++k) {
    d(k) = s.at(k);
    if (!(d(k) >= 0 && std::isfinite(d(k))))
      throw py::value_error(std::string(name) + "[" + std::to_string(k) +
                            "] must be a finite standard deviation >= 0");
  }
  return d.cwiseAbs2().asDiagonal();
}

void set_bounds(SearchSpaceSpec& s, const py::object& lower, const py::object& upper, int n,
                const char* expected) {
  if (lower.is_none() != upper.is_none())
    throw py::value_error("give both lower and upper bounds, or neither");
  if (lower.is_none()) return;
  const DoubleArray lo = real_array(lower, "lower", {n}, expected);
  const DoubleArray hi = real_array(upper, "upper", {n}, expected);
  s.cem.lower = Eigen::Map<const Eigen::VectorXd>(lo.data(), n);
  s.cem.upper = Eigen::Map<const Eigen::VectorXd>(hi.data(), n);
}

SearchSpaceSpec se3_space(const py::handle& mean, const py::handle& std_or_cov,
                          const py::object& lower, const py::object& upper, double elite_fraction,
                          double std_floor) {
  SearchSpaceSpec s;
  s.se3 = true;
  s.mean_pose = pose_from_array(mean, "mean");
  s.covariance = covariance_from(std_or_cov, 6, "std");
  s.cem.elite_fraction = elite_fraction;
  s.cem.std_floor = std_floor;
  set_bounds(s, lower, upper, 3, "(3,) (bounds on the translation)");
  // The proposer checks the rest (elite fraction, floors, lower <= upper) with named errors.
  CemProposer<Se3Space>(s.mean_pose, s.covariance, s.cem);
  return s;
}

SearchSpaceSpec euclidean_space(const py::handle& mean, const py::handle& std_or_cov,
                                const py::object& lower, const py::object& upper,
                                double elite_fraction, double std_floor) {
  SearchSpaceSpec s;
  s.se3 = false;
  const DoubleArray m = real_array(mean, "mean", {-1}, "(n,)");
  const int n = static_cast<int>(m.shape(0));
  if (n < 1) throw py::value_error("mean must have at least one coordinate");
  s.mean_vector = Eigen::Map<const Eigen::VectorXd>(m.data(), n);
  s.covariance = covariance_from(std_or_cov, n, "std");
  s.cem.elite_fraction = elite_fraction;
  s.cem.std_floor = std_floor;
  set_bounds(s, lower, upper, n, "(n,)");
  CemProposer<EuclideanSpace>(s.mean_vector, s.covariance, s.cem);
  return s;
}

py::object to_python(const Pose& T) { return pose_array(T); }
py::object to_python(const Eigen::VectorXd& x) {
  py::array_t<double> a(x.size());
  std::copy(x.data(), x.data() + x.size(), a.mutable_data());
  return a;
}

// The Scorer (search.hpp) that calls Python. Runs with the GIL held: the search calls score() on
// this thread (max_concurrent_scores = 1).
template <typename Candidate>
struct PythonScorer {
  py::object callable;
  bool batch = false;
  bool interrupted = false;

  bool concurrent() const { return false; }

  static Score verdict(const py::handle& v) {
    if (v.is_none()) return Score::failed("the scorer returned None");
    double x = 0;
    try {
      x = v.cast<double>();
    } catch (const py::cast_error&) {
      return Score::failed("the scorer returned " + std::string(py::str(py::type::handle_of(v))) +
                           ", not a number");
    }
    if (!std::isfinite(x)) return Score::failed("the scorer returned " + std::to_string(x));
    return Score::of(x);
  }

  std::vector<Score> score(std::span<const Candidate> candidates) {
    std::vector<Score> out;
    out.reserve(candidates.size());
    const auto failed_all = [&](const std::string& why) {
      out.assign(candidates.size(), Score::failed(why));
      return out;
    };
    if (interrupted) return failed_all("interrupted");
    try {
      if (batch) {
        py::list items;
        for (const auto& c : candidates) items.append(to_python(c));
        const py::object r = callable(items);
        const auto seq = r.cast<py::sequence>();
        if (seq.size() != candidates.size())
          return failed_all("the scorer returned " + std::to_string(seq.size()) +
                            " scores for " + std::to_string(candidates.size()) + " candidates");
        for (const auto& v : seq) out.push_back(verdict(v));
      } else {
        for (const auto& c : candidates) {
          try {
            out.push_back(verdict(callable(to_python(c))));
          } catch (py::error_already_set& e) {
            if (e.matches(PyExc_KeyboardInterrupt)) throw;
            out.push_back(Score::failed(std::string("the scorer raised ") + e.what()));
          }
        }
      }
    } catch (py::error_already_set& e) {
      if (e.matches(PyExc_KeyboardInterrupt)) {
        interrupted = true;
        return failed_all("interrupted");
      }
      return failed_all(std::string("the scorer raised ") + e.what());
    } catch (const py::cast_error&) {
      return failed_all("the batch scorer must return a sequence of numbers");
    }
    return out;
  }
};

template <typename Space, typename Candidate>
py::dict run_search(const Candidate& anchor, const SearchSpaceSpec& spec, const py::object& scorer,
                    int rounds, int per_round, long long seed, bool batch) {
  if (seed < 0) throw py::value_error("seed must be >= 0");
  CemProposer<Space> proposer(anchor, spec.covariance, spec.cem);
  PythonScorer<Candidate> s{scorer, batch};
  SearchOptions options;
  options.rounds = rounds;
  options.proposals_per_round = per_round;
  Rng gen(static_cast<std::uint64_t>(seed));
  const auto result = cross_entropy_search(anchor, proposer, s, options, gen,
                                           [&](const SearchProgress<Candidate>&) {
                                             return s.interrupted ||
                                                    PyErr_CheckSignals() != 0;
                                           });
  if (s.interrupted || PyErr_Occurred()) {
    if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  py::list history;
  for (const auto& e : result.history) {
    py::dict d;
    d["candidate"] = to_python(e.candidate);
    d["score"] = e.score.value;
    d["failure"] = e.score.failure;
    d["round"] = e.round;
    d["index"] = e.index;
    history.append(d);
  }
  py::dict out;
  out["best"] = to_python(result.best.candidate);
  out["best_score"] = result.best.score.value;
  out["found_valid"] = result.found_valid;
  out["rounds_completed"] = result.rounds_completed;
  out["history"] = history;
  return out;
}

py::dict cross_entropy_search_py(const SearchSpaceSpec& space, const py::object& scorer,
                                 int rounds, int per_round, long long seed, bool batch) {
  if (!PyCallable_Check(scorer.ptr())) throw py::value_error("scorer must be callable");
  if (space.se3) return run_search<Se3Space>(space.mean_pose, space, scorer, rounds, per_round, seed, batch);
  return run_search<EuclideanSpace>(space.mean_vector, space, scorer, rounds, per_round, seed, batch);
}

}  // namespace

void bind_search(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<SearchSpaceSpec>(m, "SearchSpace",
                              "A Gaussian search distribution: use codex.Se3Space or "
                              "codex.EuclideanSpace to make one")
      .def_property_readonly("dimension",
                             [](const SearchSpaceSpec& s) {
                               return s.se3 ? 6 : static_cast<int>(s.mean_vector.size());
                             })
      .def_property_readonly("is_se3", [](const SearchSpaceSpec& s) { return s.se3; });
  m.def("Se3Space", &se3_space, "mean"_a, "std"_a, "lower"_a = py::none(), "upper"_a = py::none(),
        "elite_fraction"_a = 0.1, "std_floor"_a = 1e-3,
        R"(Gaussian CEM on poses: mean a 4x4 pose (the anchor, scored first); std (6,) standard
deviations of [translation (world, m); rotation vector (object frame, rad)] or a (6, 6)
covariance; lower/upper (3,) box bounds on the translation.)");
  m.def("EuclideanSpace", &euclidean_space, "mean"_a, "std"_a, "lower"_a = py::none(),
        "upper"_a = py::none(), "elite_fraction"_a = 0.1, "std_floor"_a = 0.0,
        R"(Gaussian CEM on R^n: mean (n,) (the anchor, scored first); std (n,) or covariance (n, n);
lower/upper (n,) box bounds.)");
  m.def("cross_entropy_search", &cross_entropy_search_py, "space"_a, "scorer"_a, "rounds"_a = 6,
        "per_round"_a = 10, "seed"_a = 1, "batch"_a = false,
        R"(Algorithm 1 of CoDex: score the anchor (the space's mean), then `rounds` rounds of
`per_round` proposals from the refitted Gaussian. scorer(candidate) -> float (higher is better),
or with batch=True scorer(list of candidates) -> list of floats; candidates are 4x4 arrays on
Se3Space and (n,) arrays on EuclideanSpace. None, NaN or an exception is a failed score, recorded
with its reason. Returns a dict: best, best_score, found_valid, rounds_completed, history (one
dict per scored candidate: candidate, score, failure, round, index). A seed reproduces a search.)");
}

}  // namespace codex::python
