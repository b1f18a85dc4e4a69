// Closest points of two line segments in 3-D (Ericson, "Real-Time Collision Detection", 2005,
// section 5.1.9), for capsule-capsule distances: two capsules are apart by the segments' distance
// minus both radii.
#pragma once

#include <codex/geometry/se3.hpp>

#include <algorithm>

namespace codex {

struct SegmentClosestPoints {
  double s = 0, t = 0;  // parameters in [0, 1] along the first and the second segment
  Vector3 on_first = Vector3::Zero(), on_second = Vector3::Zero();
  double distance = 0;
};

// The closest points of segments [p1, q1] and [p2, q2]; degenerate (zero-length) segments are
// points. Where the closest pair is not unique (parallel segments), one of the pairs.
inline SegmentClosestPoints closest_points_between_segments(const Vector3& p1, const Vector3& q1,
                                                            const Vector3& p2, const Vector3& q2) {
  constexpr double kEps = 1e-18;
  const Vector3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= kEps && e <= kEps) {
    s = t = 0;
  } else if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  SegmentClosestPoints out;
  out.s = s;
  out.t = t;
  out.on_first = p1 + s * d1;
  out.on_second = p2 + t * d2;
  out.distance = (out.on_first - out.on_second).norm();
  return out;
}

}  // namespace codex
