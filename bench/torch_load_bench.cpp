// The two start-up costs of a torchscript: scorer, apart (issue 15's load target):
//   BM_TorchPluginLoad       loading the TorchScript plug-in, eq_torch.so, and with it libtorch's
//                            ~285 shared libraries: once per process, on the first torchscript:
//                            model (Python pays the same at `import torch`). One iteration: it
//                            must be the process's first load, so run this binary whole or with
//                            a filter that keeps it first.
//   BM_TorchScriptModelLoad  one model, the plug-in already loaded: torch::jit::load, eval() and
//                            freezing (what Python's torch.jit.load does, plus torch.jit.freeze),
//                            without the probe or a forward pass.
// The model is $EQ_BENCH_TORCHSCRIPT, else the C4 fixture tests/fixtures/torchscript/c4_sym.pt.
// Without the plug-in (no libtorch at build time) both are reported as skipped with the reason.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "eq/error.hpp"
#include "eq/score/torch_plugin.hpp"

namespace {

std::string torch_bench_model() {
  const char* given = std::getenv("EQ_BENCH_TORCHSCRIPT");
  return given && *given ? given : EQ_BENCH_SOURCE_DIR "/tests/fixtures/torchscript/c4_sym.pt";
}

void BM_TorchPluginLoad(benchmark::State& state) {
  for (auto _ : state) {
    const eq::TorchPlugin& plugin = eq::torch_plugin();
    if (!plugin.loaded()) {
      state.SkipWithError(plugin.problem.c_str());
      return;
    }
    benchmark::DoNotOptimize(&plugin);
  }
}
BENCHMARK(BM_TorchPluginLoad)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_TorchScriptModelLoad(benchmark::State& state) {
  const std::string model = torch_bench_model();
  if (!eq::torch_plugin().loaded()) {
    state.SkipWithError(eq::torch_plugin().problem.c_str());
    return;
  }
  for (auto _ : state) {
    try {
      eq::TorchNetwork network(model, "cpu", 1);
      benchmark::DoNotOptimize(&network);
    } catch (const eq::Error& e) {
      state.SkipWithError(e.what());
      return;
    }
  }
}
BENCHMARK(BM_TorchScriptModelLoad)->Unit(benchmark::kMillisecond);

}  // namespace
