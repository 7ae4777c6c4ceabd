#pragma once
// The benchmark families registered at run time, from main (bench_main.cpp): their names and
// arguments come from the estimator table (bench/problems.hpp) and the scenario files, which
// static initialisers must not touch.
namespace mgtcal::bench {

/// BM_<Stage>_<estimator>[_<solver>]/poses:N for every candidate and pose count, with the
/// growth fitted by Google Benchmark (oN).
void register_estimator_benchmarks();
/// BM_Pipeline_<choice> (one paper-sized trial through the three stages) and
/// BM_Runner_paper/threads:T (trials per second of the paper scenario through the runner).
void register_pipeline_benchmarks();
/// BM_Trial_<workload>/part:<part> (one Monte-Carlo trial of the reference workload and of the
/// paper scenario, whole and by part).
void register_trial_benchmarks();

}  // namespace mgtcal::bench
