// Defensive parsing of VLM replies. Models wrap JSON in prose or code fences, break it, leave out
// fields, and give values out of range: every such reply becomes a failure with the reason, never
// an exception or a made-up value.
#pragma once

#include <codex/io/utf8.hpp>
#include <codex/kinematics/leap_hand.hpp>

#include <nlohmann/json.hpp>

#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace codex::vlm {

// The first balanced {...} in `text` that parses as a JSON object (strings and escapes respected
// while matching braces).
inline std::optional<nlohmann::json> extract_json_object(const std::string& text,
                                                         std::string* why = nullptr) {
  for (std::size_t start = text.find('{'); start != std::string::npos;
       start = text.find('{', start + 1)) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (std::size_t i = start; i < text.size(); ++i) {
      const char c = text[i];
      if (in_string) {
        if (escaped)
          escaped = false;
        else if (c == '\\')
          escaped = true;
        else if (c == '"')
          in_string = false;
        continue;
      }
      if (c == '"')
        in_string = true;
      else if (c == '{')
        ++depth;
      else if (c == '}' && --depth == 0) {
        const auto parsed =
            nlohmann::json::parse(text.substr(start, i - start + 1), nullptr, false);
        if (!parsed.is_discarded() && parsed.is_object()) return parsed;
        break;
      }
    }
  }
  if (why)
    *why = text.find('{') == std::string::npos ? "no JSON object in the reply"
                                               : "the reply's JSON does not parse";
  return std::nullopt;
}

struct ParsedScore {
  std::optional<double> score;
  std::string failure;  // why there is no score
};

// {"score": s, ...} with s a finite number in [lo, hi].
inline ParsedScore parse_score_reply(const std::string& text, double lo = 0.0, double hi = 10.0) {
  ParsedScore out;
  const auto j = extract_json_object(text, &out.failure);
  if (!j) return out;
  const auto it = j->find("score");
  if (it == j->end()) {
    out.failure = "the reply has no \"score\" field";
    return out;
  }
  double v = 0;
  if (it->is_number()) {
    v = it->get<double>();
  } else if (it->is_string()) {  // "7" or "7/10"
    const std::string s = it->get<std::string>();
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    if (end == s.c_str()) {
      out.failure = "\"score\" is not a number: \"" + io::sanitize_utf8(s, 40) + "\"";
      return out;
    }
  } else {
    out.failure = "\"score\" is not a number";
    return out;
  }
  if (!std::isfinite(v) || v < lo || v > hi) {
    out.failure = "\"score\" " + std::to_string(v) + " is out of range [" + std::to_string(lo) +
                  ", " + std::to_string(hi) + "]";
    return out;
  }
  out.score = v;
  return out;
}

struct ParsedPoses {
  std::vector<Pose> poses;
  std::vector<std::string> failures;  // one per entry that was refused, and why
};

// {"poses": [{"position": [x, y, z], "rpy_deg": [roll, pitch, yaw]}, ...]} in the world frame;
// positions must lie within `max_distance_m` of `near` (a guard against nonsense coordinates).
inline ParsedPoses parse_pose_proposals(const std::string& text, const Vector3& near,
                                        double max_distance_m) {
  ParsedPoses out;
  std::string why;
  const auto j = extract_json_object(text, &why);
  if (!j) {
    out.failures.push_back(why);
    return out;
  }
  const auto it = j->find("poses");
  if (it == j->end() || !it->is_array()) {
    out.failures.push_back("the reply has no \"poses\" array");
    return out;
  }
  for (std::size_t i = 0; i < it->size(); ++i) {
    const auto& p = (*it)[i];
    const std::string name = "poses[" + std::to_string(i) + "]";
    const auto triple = [&](const char* key, Vector3& v) {
      if (!p.is_object() || !p.contains(key) || !p[key].is_array() || p[key].size() != 3)
        return false;
      for (int k = 0; k < 3; ++k) {
        if (!p[key][k].is_number()) return false;
        v(k) = p[key][k].get<double>();
      }
      return v.allFinite();
    };
    Vector3 position, rpy;
    if (!triple("position", position)) {
      out.failures.push_back(name + ": \"position\" must be three finite numbers");
      continue;
    }
    if (!triple("rpy_deg", rpy)) {
      out.failures.push_back(name + ": \"rpy_deg\" must be three finite numbers");
      continue;
    }
    if ((position - near).norm() > max_distance_m) {
      out.failures.push_back(name + ": position is more than " + std::to_string(max_distance_m) +
                             " m from the scene");
      continue;
    }
    out.poses.push_back(urdf_origin(position, rpy * std::numbers::pi / 180.0));
  }
  return out;
}

}  // namespace codex::vlm
