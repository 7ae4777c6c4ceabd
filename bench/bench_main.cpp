// mgtcal_bench: Google Benchmark's command line, with the build recorded in the output's context.
#include <benchmark/benchmark.h>

#include "bench/suites.hpp"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("mgtcal_build_type", MGTCAL_BUILD_TYPE);
  benchmark::AddCustomContext("mgtcal_compiler", MGTCAL_COMPILER);
  mgtcal::bench::register_estimator_benchmarks();
  mgtcal::bench::register_pipeline_benchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
