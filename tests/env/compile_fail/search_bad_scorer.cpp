// Must NOT compile: the scorer has no concurrent(). The error must say so.
#include <codex/cem/cem_proposer.hpp>
#include <codex/cem/search.hpp>

struct NoConcurrent {
  std::vector<codex::Score> score(std::span<const Eigen::VectorXd> batch) {
    return std::vector<codex::Score>(batch.size());
  }
};

int main() {
  codex::GaussianProposer proposer(Eigen::VectorXd::Zero(2), Eigen::MatrixXd::Identity(2, 2));
  NoConcurrent scorer;
  codex::Rng gen(1);
  const auto r = codex::cross_entropy_search(Eigen::VectorXd(Eigen::VectorXd::Zero(2)), proposer,
                                             scorer, codex::SearchOptions{}, gen);
  return r.rounds_completed;
}
