// Strict parsing of command-line values, shared by every codex program: a value is accepted only
// when all of it is a number of the wanted kind within the wanted range, so "2.9", "1e10", "" or
// "12abc" given for a count are refused by name instead of being truncated, wrapped or read as 0.
#pragma once

#include <codex/error.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace codex::io {

// The whole of `text` as a base-10 integer in [lo, hi]; throws Error naming `option` otherwise.
inline long long parse_integer_argument(std::string_view option, std::string_view text,
                                        long long lo = std::numeric_limits<long long>::min(),
                                        long long hi = std::numeric_limits<long long>::max()) {
  std::string_view s = text;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (s.empty() || ec == std::errc::invalid_argument || end != s.data() + s.size())
    throw Error(std::string(option) + " needs an integer in " + range + " (got '" +
                std::string(text) + "')");
  if (ec == std::errc::result_out_of_range || v < lo || v > hi)
    throw Error(std::string(option) + " must be in " + range + " (got '" + std::string(text) +
                "')");
  return v;
}

namespace detail {
// A bound as a user would write it: the shortest text that reads back as the same double
// (0.1, not 0.10000000000000001).
inline std::string shortest_number(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}
}  // namespace detail

// The whole of `text` as a finite decimal number in [lo, hi].
inline double parse_number_argument(std::string_view option, std::string_view text,
                                    double lo = -std::numeric_limits<double>::infinity(),
                                    double hi = std::numeric_limits<double>::infinity()) {
  std::string_view s = text;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    throw Error(std::string(option) + " needs a finite number (got '" + std::string(text) + "')");
  if (v < lo || v > hi)
    throw Error(std::string(option) + " must be in [" + detail::shortest_number(lo) + ", " +
                detail::shortest_number(hi) + "] (got '" + std::string(text) + "')");
  return v;
}

// `count` comma-separated finite numbers ("0.1,0,-2").
inline std::vector<double> parse_number_list_argument(std::string_view option,
                                                      std::string_view text, std::size_t count) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    out.push_back(parse_number_argument(option, text.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (out.size() != count)
    throw Error(std::string(option) + " needs " + std::to_string(count) +
                " comma-separated numbers (got '" + std::string(text) + "')");
  return out;
}

}  // namespace codex::io
