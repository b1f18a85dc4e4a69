// codex's exception type and the argument checks every module shares.
//
// Bad input (NaN, wrong sizes, non-unit vectors where units are required, malformed files) throws
// codex::Error with a message that names the argument and its value. Expected numerical outcomes
// (an infeasible problem, a grasp not in force closure) are returned as values instead.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace codex {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error("codex: " + message) {}
};

// What a program prints after its own name ("codex-demo: ..."): the exception's message without
// codex::Error's "codex: ", which would name the library a second time.
inline std::string_view message_for_program(const std::exception& e) {
  std::string_view m = e.what();
  if (dynamic_cast<const Error*>(&e) && m.rfind("codex: ", 0) == 0) m.remove_prefix(7);
  return m;
}

namespace detail {

// Values in messages: exactly (17 significant digits) unless a precision is asked, as for a
// measurement a person reads (4: "0.3 m below", not "0.29999999999999999").
inline std::string format_value(double v, int precision = 17) {
  std::ostringstream out;
  out.precision(precision);
  out << v;
  return out.str();
}

template <typename Derived>
std::string format_value(const Eigen::DenseBase<Derived>& v, int precision = 17) {
  std::ostringstream out;
  out.precision(precision);
  out << '(';
  bool first = true;
  for (Eigen::Index c = 0; c < v.cols(); ++c) {
    for (Eigen::Index r = 0; r < v.rows(); ++r) {
      if (!first) out << ", ";
      first = false;
      out << static_cast<double>(v.derived().coeff(r, c));
    }
  }
  out << ')';
  return out.str();
}

[[noreturn]] inline void throw_bad_argument(std::string_view name, const std::string& value,
                                            std::string_view requirement) {
  throw Error("argument '" + std::string(name) + "' = " + value + " " + std::string(requirement));
}

inline void require_finite(std::string_view name, double v) {
  if (!std::isfinite(v)) throw_bad_argument(name, format_value(v), "must be finite");
}

template <typename Derived>
void require_finite(std::string_view name, const Eigen::DenseBase<Derived>& v) {
  if (!v.derived().allFinite()) throw_bad_argument(name, format_value(v), "must be finite");
}

inline void require_positive(std::string_view name, double v) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw_bad_argument(name, format_value(v), "must be positive and finite");
}

// Unit vectors are accepted within a relative tolerance so that values read from files or produced
// by float arithmetic pass; anything further off is a caller bug worth reporting.
inline constexpr double kUnitTolerance = 1e-6;

template <typename Derived>
void require_unit(std::string_view name, const Eigen::MatrixBase<Derived>& v,
                  double tolerance = kUnitTolerance) {
  require_finite(name, v);
  const double norm = static_cast<double>(v.norm());
  if (std::abs(norm - 1.0) > tolerance)
    throw_bad_argument(name, format_value(v),
                       "must be a unit vector (norm " + format_value(norm) + ")");
}

}  // namespace detail
}  // namespace codex
