// PPO update throughput: samples per second through one epoch (shuffled minibatches of 512, loss,
// gradient, clipping, Adam) for 3 x 256 tanh actor and critic, 64-d observations, 38-d actions (the
// primitive's action size), in float and double, on 1 and 2 threads (Eigen's OpenMP GEMM). The
// same epoch in LibTorch, measured in the same run, is ppo_update_libtorch_benchmark (built when
// LibTorch is found).
#include "ppo_update_codex.hpp"

using codex_benchmarks::BM_PpoEpoch;

BENCHMARK(BM_PpoEpoch<float>)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PpoEpoch<double>)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
