// Must NOT compile: the object's field has no hessian(). The error must name it.
#include <codex/synthesis/synthesizer.hpp>

struct NoHessian {
  double distance(const codex::Vector3& p) const { return p.norm() - 0.04; }
  codex::Vector3 gradient(const codex::Vector3& p) const { return p.normalized(); }
};

int main() {
  const codex::LeapHand hand;
  const NoHessian ball;
  const Eigen::AlignedBox3d bounds(codex::Vector3::Constant(-0.04), codex::Vector3::Constant(0.04));
  codex::FunctionalGraspSynthesizer<NoHessian> synth(hand, ball, bounds, codex::ActuationSpec{},
                                                     codex::SynthesisOptions{});
  return 0;
}
