// Closest points of two segments: closed-form cases and agreement with brute force.
#include <codex/geometry/segment_distance.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

using codex::Vector3;

TEST(SegmentDistance, ClosedFormCases) {
  // Skew perpendicular segments one unit apart along z, crossing over their midpoints.
  auto r = codex::closest_points_between_segments(Vector3(-1, 0, 0), Vector3(1, 0, 0),
                                                  Vector3(0, -1, 1), Vector3(0, 1, 1));
  EXPECT_NEAR(r.distance, 1.0, 1e-15);
  EXPECT_NEAR(r.s, 0.5, 1e-15);
  EXPECT_NEAR(r.t, 0.5, 1e-15);
  // Parallel, overlapping: the distance between the lines.
  r = codex::closest_points_between_segments(Vector3(0, 0, 0), Vector3(2, 0, 0), Vector3(1, 3, 0),
                                             Vector3(3, 3, 0));
  EXPECT_NEAR(r.distance, 3.0, 1e-15);
  // Collinear, disjoint: end to end.
  r = codex::closest_points_between_segments(Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(3, 0, 0),
                                             Vector3(5, 0, 0));
  EXPECT_NEAR(r.distance, 2.0, 1e-15);
  EXPECT_EQ(r.s, 1.0);
  EXPECT_EQ(r.t, 0.0);
  // A point and a segment; two points.
  r = codex::closest_points_between_segments(Vector3(0, 2, 0), Vector3(0, 2, 0), Vector3(-1, 0, 0),
                                             Vector3(1, 0, 0));
  EXPECT_NEAR(r.distance, 2.0, 1e-15);
  r = codex::closest_points_between_segments(Vector3(0, 0, 0), Vector3(0, 0, 0), Vector3(3, 4, 0),
                                             Vector3(3, 4, 0));
  EXPECT_NEAR(r.distance, 5.0, 1e-15);
}

TEST(SegmentDistance, AgreesWithBruteForceAndIsSymmetric) {
  std::mt19937_64 gen(17);
  std::normal_distribution<double> n(0, 1);
  const auto v = [&] { return Vector3(n(gen), n(gen), n(gen)); };
  for (int t = 0; t < 300; ++t) {
    const Vector3 p1 = v(), q1 = v(), p2 = v(), q2 = v();
    const auto r = codex::closest_points_between_segments(p1, q1, p2, q2);
    ASSERT_GE(r.s, 0.0);
    ASSERT_LE(r.s, 1.0);
    ASSERT_GE(r.t, 0.0);
    ASSERT_LE(r.t, 1.0);
    EXPECT_NEAR(r.distance, (r.on_first - r.on_second).norm(), 1e-12);
    double brute = 1e9;
    for (int i = 0; i <= 200; ++i)
      for (int j = 0; j <= 200; ++j)
        brute = std::min(brute, (p1 + (q1 - p1) * (i / 200.0) - p2 - (q2 - p2) * (j / 200.0)).norm());
    EXPECT_LE(r.distance, brute + 1e-12);  // never worse than any sampled pair
    // and within the sampling's resolution: half a step along each segment
    EXPECT_GE(r.distance, brute - ((q1 - p1).norm() + (q2 - p2).norm()) / 400 - 1e-12);
    const auto swapped = codex::closest_points_between_segments(p2, q2, p1, q1);
    EXPECT_NEAR(swapped.distance, r.distance, 1e-12);
  }
}

}  // namespace
