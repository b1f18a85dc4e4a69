#include <codex/grasp/wrench_matrix.hpp>

#include <gtest/gtest.h>

#include <numbers>

namespace {

using codex::Contact;
using codex::Vector3;

TEST(FrictionPyramid, EdgesHaveUnitNormAndTheConeHalfAngle) {
  for (double mu : {0.1, 0.5, 1.3})
    for (int ns : {3, 4, 7, 8}) {
      for (int j = 0; j < ns; ++j) {
        const Vector3 e = codex::friction_pyramid_edge(mu, ns, j);
        EXPECT_NEAR(e.norm(), 1.0, 1e-15);
        EXPECT_NEAR(std::hypot(e.x(), e.y()) / e.z(), mu, 1e-14);  // on the cone's surface
        EXPECT_NEAR(std::atan2(e.y(), e.x()),
                    std::remainder(2 * std::numbers::pi * j / ns, 2 * std::numbers::pi), 1e-14);
      }
    }
}

TEST(WrenchMatrix, ColumnsAreForcesAndTorquesAboutTheOrigin) {
  std::vector<Contact> contacts(2);
  contacts[0].p_object = Vector3(0.1, 0.0, 0.0);
  contacts[0].n_object = Vector3(-1, 0, 0);
  contacts[1].p_object = Vector3(0.0, 0.2, 0.3);
  contacts[1].n_object = Vector3(0, -0.6, -0.8);
  contacts[1].tangent_object = Vector3(1, 0, 0);
  const codex::FrictionModel model{0.4, 5, 2.0};
  const codex::WrenchMatrix W = codex::primitive_wrench_matrix(contacts, model);
  ASSERT_EQ(W.cols(), 10);
  for (int i = 0; i < 2; ++i) {
    const codex::Matrix3 R = codex::contact_frame(contacts[i]);
    for (int j = 0; j < 5; ++j) {
      const Vector3 f = R * codex::friction_pyramid_edge(0.4, 5, j);
      EXPECT_TRUE(W.col(5 * i + j).head<3>().isApprox(f, 1e-15));
      EXPECT_TRUE(W.col(5 * i + j).tail<3>().isApprox(contacts[i].p_object.cross(f) / 2.0, 1e-15));
      EXPECT_GT(f.dot(contacts[i].n_object), 0.0);  // pushes into the object
    }
  }
  // The explicit tangent orients edge 0 of contact 1: it leans towards +x.
  EXPECT_GT(W.col(5).head<3>().x(), 0.0);
  EXPECT_NEAR(W.col(5).head<3>().dot(Vector3(0, 0.8, -0.6)), 0.0, 1e-15);
}

TEST(WrenchMatrix, ReusedMatrixKeepsItsStorage) {
  std::vector<Contact> contacts(3);
  codex::WrenchMatrix W;
  codex::primitive_wrench_matrix(contacts, {}, W);
  const double* data = W.data();
  contacts[1].p_object = Vector3(1, 2, 3);
  codex::primitive_wrench_matrix(contacts, {}, W);
  EXPECT_EQ(W.data(), data);
}

}  // namespace
