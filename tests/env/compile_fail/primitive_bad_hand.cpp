// Must NOT compile: a user's hand lacks reference_posture(). The primitive on it must say so.
#include <codex/primitive/primitive.hpp>

#include "../../support/three_finger_hand.hpp"

struct NoPosture : codex::testing::ThreeFingerHand {
  Eigen::VectorXd reference_posture() const = delete;
};

int main() {
  const NoPosture hand;
  const codex::BasicGraspMoveActuatePrimitive<NoPosture> primitive(hand);
  return static_cast<int>(primitive.timing().period_s);
}
