#include <codex/geometry/so3_sampling.hpp>
#include <codex/kinematics/kinematic_tree.hpp>

#include <gtest/gtest.h>

namespace {

using codex::JointSpec;
using codex::JointType;
using codex::KinematicTree;
using codex::Pose;
using codex::Vector3;

// A small tree with every joint type and a branch: root -> r1 (revolute) -> p (prismatic) -> f
// (fixed) and root -> r2 (revolute, explicit coordinate 0).
KinematicTree make_tree(std::mt19937_64& gen) {
  KinematicTree tree("base");
  const auto random_origin = [&] {
    return codex::make_pose<double>(codex::random_rotation(gen), 0.1 * codex::random_normal3(gen));
  };
  JointSpec a{"r1",
              JointType::kRevolute,
              0,
              random_origin(),
              codex::random_normal3(gen).normalized(),
              -2,
              2,
              1};
  const int l1 = tree.add_joint(a, "l1");
  JointSpec b{"p",
              JointType::kPrismatic,
              l1,
              random_origin(),
              codex::random_normal3(gen).normalized(),
              -0.1,
              0.1,
              2};
  const int l2 = tree.add_joint(b, "l2");
  JointSpec c{"f", JointType::kFixed, l2, random_origin(), Vector3::UnitZ(), 0, 0, -1};
  tree.add_joint(c, "l3");
  JointSpec d{"r2",
              JointType::kRevolute,
              0,
              random_origin(),
              codex::random_normal3(gen).normalized(),
              -1,
              1,
              0};
  tree.add_joint(d, "l4");
  return tree;
}

TEST(KinematicTree, ForwardKinematicsComposesOrigins) {
  std::mt19937_64 gen(701);
  const KinematicTree tree = make_tree(gen);
  ASSERT_EQ(tree.num_dofs(), 3);
  auto s = tree.make_state();
  const Eigen::Vector3d q(0.3, -0.7, 0.05);
  const Pose base = codex::make_pose<double>(codex::random_rotation(gen), Vector3(1, 2, 3));
  tree.forward_kinematics(q, base, s);
  const auto rot = [&](int j, double angle) {
    Pose R = Pose::Identity();
    R.linear() = Eigen::AngleAxisd(angle, tree.joint(j).axis).toRotationMatrix();
    return R;
  };
  Pose trans = Pose::Identity();
  trans.translation() = tree.joint(1).axis * q(2);
  const Pose l1 = base * tree.joint(0).T_parent_joint * rot(0, q(1));
  const Pose l2 = l1 * tree.joint(1).T_parent_joint * trans;
  const Pose l3 = l2 * tree.joint(2).T_parent_joint;
  const Pose l4 = base * tree.joint(3).T_parent_joint * rot(3, q(0));
  EXPECT_TRUE(s.T_world_link[1].isApprox(l1, 1e-14));
  EXPECT_TRUE(s.T_world_link[2].isApprox(l2, 1e-14));
  EXPECT_TRUE(s.T_world_link[3].isApprox(l3, 1e-14));
  EXPECT_TRUE(s.T_world_link[4].isApprox(l4, 1e-14));
}

TEST(KinematicTree, JacobiansMatchFiniteDifferencesInWorldLocalAndFloatingForms) {
  std::mt19937_64 gen(702);
  const KinematicTree tree = make_tree(gen);
  auto s = tree.make_state();
  const Eigen::Vector3d q(0.2, 0.4, -0.03);
  const Pose base = codex::make_pose<double>(codex::random_rotation(gen), Vector3(0.1, 0.2, 0.3));
  const Vector3 p_link(0.02, -0.05, 0.01);
  for (int link : {2, 3, 4}) {
    tree.forward_kinematics(q, base, s);
    KinematicTree::Jacobian J(6, 3), Jl(6, 3), Jf(6, 9);
    tree.point_jacobian(s, link, p_link, J);
    tree.point_jacobian_local(s, link, p_link, Jl);
    tree.floating_point_jacobian(s, link, p_link, Jf);
    const Pose T0 = s.T_world_link[link];
    const double h = 1e-6;
    auto sp = s;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d qp = q, qm = q;
      qp(k) += h;
      qm(k) -= h;
      tree.forward_kinematics(qp, base, sp);
      const Pose Tp = sp.T_world_link[link];
      tree.forward_kinematics(qm, base, sp);
      const Pose Tm = sp.T_world_link[link];
      const Vector3 v = (Tp * p_link - Tm * p_link) / (2 * h);
      const Vector3 w =
          codex::so3_log(codex::Matrix3(Tp.linear() * Tm.linear().transpose())) / (2 * h);
      EXPECT_NEAR((J.col(k).head<3>() - v).norm(), 0.0, 1e-8) << "link " << link << " dof " << k;
      EXPECT_NEAR((J.col(k).tail<3>() - w).norm(), 0.0, 1e-8);
      EXPECT_NEAR((Jl.col(k).head<3>() - T0.linear().transpose() * v).norm(), 0.0, 1e-8);
      EXPECT_TRUE(Jf.col(6 + k).isApprox(J.col(k)) || J.col(k).isZero());
    }
    // Base twist columns: perturb the base by a world rotation about its origin and a translation.
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> xi = Eigen::Matrix<double, 6, 1>::Zero();
      xi(k) = h;
      const auto moved = [&](double sign) {
        Pose b = base;
        b.linear() = codex::so3_exp(Vector3(sign * xi.tail<3>())) * base.linear();
        b.translation() += sign * xi.head<3>();
        tree.forward_kinematics(q, b, sp);
        return Vector3(sp.T_world_link[link] * p_link);
      };
      const Vector3 v = (moved(1) - moved(-1)) / (2 * h);
      EXPECT_NEAR((Jf.col(k).head<3>() - v).norm(), 0.0, 1e-8) << "base column " << k;
    }
  }
}

TEST(KinematicTree, PointGradientIsTheProjectedJacobianAndAddsIntoTheRow) {
  std::mt19937_64 gen(704);
  const KinematicTree tree = make_tree(gen);
  auto s = tree.make_state();
  const Eigen::Vector3d q(-0.4, 0.9, 0.06);
  const Pose base = codex::make_pose<double>(codex::random_rotation(gen), Vector3(0.3, -0.1, 0.2));
  tree.forward_kinematics(q, base, s);
  for (int link : {1, 2, 3, 4}) {
    const Vector3 p_link = 0.05 * codex::random_normal3(gen);
    const Vector3 g = codex::random_normal3(gen);
    KinematicTree::Jacobian J(6, 3);
    tree.point_jacobian(s, link, p_link, J);
    // Written into the middle of a longer row that already holds values: only the first
    // num_dofs entries of the passed block change, by g' J.
    Eigen::Matrix<double, 1, 7> row;
    row << 1, 2, 3, 4, 5, 6, 7;
    const Eigen::Matrix<double, 1, 7> before = row;
    tree.add_point_gradient(s, link, s.T_world_link[link] * p_link, g, row.segment<3>(2));
    const Eigen::Matrix<double, 1, 3> expected = g.transpose() * J.topRows<3>();
    EXPECT_NEAR((row.segment<3>(2) - before.segment<3>(2) - expected).norm(), 0.0, 1e-12)
        << "link " << link;
    EXPECT_EQ(row.head<2>(), before.head<2>());
    EXPECT_EQ(row.tail<2>(), before.tail<2>());
  }
}

TEST(KinematicTree, LimitsAndBadInput) {
  std::mt19937_64 gen(703);
  const KinematicTree tree = make_tree(gen);
  EXPECT_TRUE(tree.within_limits(Eigen::Vector3d(0.5, 1.0, 0.0)));
  EXPECT_FALSE(tree.within_limits(Eigen::Vector3d(1.5, 1.0, 0.0)));
  EXPECT_EQ(tree.clamp_to_limits(Eigen::Vector3d(1.5, -3.0, 0.2)), Eigen::Vector3d(1.0, -2.0, 0.1));
  auto s = tree.make_state();
  EXPECT_THROW(tree.forward_kinematics(Eigen::Vector2d(0, 0), Pose::Identity(), s), codex::Error);
  EXPECT_THROW(tree.forward_kinematics(Eigen::Vector3d(0, std::nan(""), 0), Pose::Identity(), s),
               codex::Error);
  KinematicTree bad("base");
  JointSpec j{"j", JointType::kRevolute, 3, Pose::Identity(), Vector3::UnitZ(), -1, 1, -1};
  EXPECT_THROW(bad.add_joint(j, "x"), codex::Error);  // no link 3
  j.parent_link = 0;
  j.axis = Vector3(0, 0, 2);
  EXPECT_THROW(bad.add_joint(j, "x"), codex::Error);  // non-unit axis
  j.axis = Vector3::UnitZ();
  j.lower = 2;
  EXPECT_THROW(bad.add_joint(j, "x"), codex::Error);  // lower > upper
  j.lower = -1;
  j.coordinate = 1;
  bad.add_joint(j, "x");
  EXPECT_FALSE(bad.complete());  // coordinate 0 has no joint
  auto bs = bad.make_state();
  EXPECT_THROW(bad.forward_kinematics(Eigen::Vector2d(0, 0), Pose::Identity(), bs), codex::Error);
}

}  // namespace
