// Session 29: the smoothed solve on 20,000 random 4-contact grasps, for callgrind (callgrind_seed1.txt). g++ -std=c++20 -O3 -DNDEBUG -isystem /usr/include/eigen3 -I include this.cpp
#include <codex/grasp/min_weight.hpp>
#include <random>
#include <cstdio>
int main(){
  codex::MinWeightMetric metric(codex::FrictionModel{0.5,4,1.0});
  std::mt19937 rng(3); std::normal_distribution<double> g;
  std::vector<codex::Contact> cs(4); std::vector<codex::ContactGradient> grads;
  double acc=0; int conv=0;
  for(int t=0;t<20000;++t){
    for(int i=0;i<4;++i){ codex::Vector3 p(g(rng),g(rng),g(rng)); p.normalize(); p*=0.04; cs[i].p_object=p; cs[i].n_object=-p.normalized(); cs[i].tangent_object=codex::default_tangent_reference(cs[i].n_object);}
    auto s=metric.evaluate(cs); if(s.status!=codex::LpStatus::kOptimal) continue;
    auto& sm=metric.smoothed_of_last_evaluation(3e-3, cs, grads); acc+=sm.value; conv+=sm.converged;
  }
  std::printf("%.17g %d\n",acc,conv);
}
