// Must NOT compile: the proposer's propose() has the wrong parameters. The error must say what
// a Proposer needs.
#include <codex/cem/search.hpp>

struct WrongPropose {
  std::vector<Eigen::VectorXd> propose(int count) { return std::vector<Eigen::VectorXd>(count); }
};
struct AScorer {
  std::vector<codex::Score> score(std::span<const Eigen::VectorXd> batch) {
    return std::vector<codex::Score>(batch.size());
  }
  bool concurrent() const { return false; }
};

int main() {
  WrongPropose proposer;
  AScorer scorer;
  codex::Rng gen(1);
  const auto r = codex::cross_entropy_search(Eigen::VectorXd(Eigen::VectorXd::Zero(2)), proposer,
                                             scorer, codex::SearchOptions{}, gen);
  return r.rounds_completed;
}
