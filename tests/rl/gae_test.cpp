#include <codex/rl/gae.hpp>

#include <gtest/gtest.h>

namespace {

using M = Eigen::MatrixXd;
using B = Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>;

TEST(Gae, HandComputedWithTerminationTruncationAndBoth) {
  // One environment, 4 steps: t0 normal, t1 terminated, t2 normal, t3 truncated (bootstraps from
  // V(final obs) = 10). A second environment repeats it with both flags at t3 (terminated wins).
  const double g = 0.9, l = 0.8;
  M r(4, 2), v(4, 2), nv(4, 2);
  r << 1, 1, 2, 2, 3, 3, 4, 4;
  v << 0.5, 0.5, 1.0, 1.0, 1.5, 1.5, 2.0, 2.0;
  nv << 1.0, 1.0, 99, 99, 2.0, 2.0, 10.0, 10.0;  // V(obs_{t+1}); ignored where terminated
  B term(4, 2), trunc(4, 2);
  term << false, false, true, true, false, false, false, true;
  trunc << false, false, false, false, false, false, true, true;
  M adv, ret;
  codex::compute_gae<double>(r, v, nv, term, trunc, g, l, adv, ret);
  // Environment 0.
  const double d3 = 4 + g * 10.0 - 2.0;  // truncated: bootstrap, chain cut
  const double d2 = 3 + g * 2.0 - 1.5;
  const double d1 = 2 + 0.0 - 1.0;  // terminated: no bootstrap
  const double d0 = 1 + g * 1.0 - 0.5;
  EXPECT_NEAR(adv(3, 0), d3, 1e-15);
  EXPECT_NEAR(adv(2, 0), d2 + g * l * d3, 1e-15);
  EXPECT_NEAR(adv(1, 0), d1, 1e-15);
  EXPECT_NEAR(adv(0, 0), d0 + g * l * d1, 1e-15);
  // Environment 1: terminated and truncated at t3 -> no bootstrap.
  EXPECT_NEAR(adv(3, 1), 4 - 2.0, 1e-15);
  EXPECT_NEAR(adv(2, 1), d2 + g * l * (4 - 2.0), 1e-15);
  EXPECT_TRUE(ret.isApprox(adv + v));
}

TEST(Gae, LambdaOneIsDiscountedReturnMinusValue) {
  M r = M::Constant(5, 1, 1.0), v = M::Zero(5, 1), nv = M::Zero(5, 1);
  B term = B::Constant(5, 1, false), trunc = B::Constant(5, 1, false);
  term(4, 0) = true;
  M adv, ret;
  codex::compute_gae<double>(r, v, nv, term, trunc, 0.5, 1.0, adv, ret);
  EXPECT_NEAR(adv(0, 0), 1 + 0.5 + 0.25 + 0.125 + 0.0625, 1e-15);
}

TEST(Gae, RejectsMismatchedShapes) {
  M r(3, 2), v(3, 1), nv(3, 2), adv, ret;
  B f = B::Constant(3, 2, false);
  EXPECT_THROW(codex::compute_gae<double>(r, v, nv, f, f, 0.9, 0.9, adv, ret), codex::Error);
}

}  // namespace
