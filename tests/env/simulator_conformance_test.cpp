// The Simulator conformance suite on the kinematic test double, for three hands.
#include <codex/kinematics/allegro_hand.hpp>

#include "../support/kinematic_sim.hpp"
#include "../support/simulator_conformance.hpp"
#include "../support/three_finger_hand.hpp"

namespace codex::testing {

template <typename H>
struct SimulatorTraits<BasicKinematicSim<H>> {
  using Hand = H;
  static const Hand& hand() {
    static const Hand h;
    return h;
  }
  static BasicKinematicSim<H> make() {
    return BasicKinematicSim<H>(hand(), hand().reference_posture(), finger_at<H>(0),
                                -Vector3::UnitX());
  }
  static Pose start_pose() {
    return make_pose<double>(Matrix3(Eigen::AngleAxisd(0.3, Vector3::UnitZ())),
                             Vector3(0.5, -0.1, 0.05));
  }
};

using KinematicSims = ::testing::Types<BasicKinematicSim<LeapHand>, BasicKinematicSim<AllegroHand>,
                                       BasicKinematicSim<ThreeFingerHand>>;
INSTANTIATE_TYPED_TEST_SUITE_P(KinematicSim, SimulatorConformance, KinematicSims);

}  // namespace codex::testing
