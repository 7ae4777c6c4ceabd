# mgtcal_bench: Google Benchmark timings, every bench_*.cpp (names BM_<Stage>_<Estimator>[_<Solver>]).
# mgtcal_solver_accuracy: final cost, iterations and failures of every solver on the shared
# objectives, as JSON. Both draw their problems from problems.cpp. scripts/run_bench.sh runs both.
add_library(mgtcal_bench_problems STATIC problems.cpp)
target_link_libraries(mgtcal_bench_problems PUBLIC mgtcal_estimators mgtcal_sim PRIVATE mgtcal_warnings)

file(GLOB MGTCAL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(mgtcal_bench ${MGTCAL_BENCH_SOURCES})
target_link_libraries(mgtcal_bench PRIVATE mgtcal_bench_problems mgtcal_experiment mgtcal_estimators mgtcal_sim
                                           benchmark::benchmark mgtcal_warnings)
target_compile_definitions(mgtcal_bench PRIVATE
  MGTCAL_SCENARIO_DIR="${MGTCAL_SOURCE_ROOT}/scenarios"
  MGTCAL_BENCH_WORKLOAD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/workloads"
  MGTCAL_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  MGTCAL_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
mgtcal_link_allocator(mgtcal_bench)

add_executable(mgtcal_solver_accuracy solver_accuracy.cpp)
target_link_libraries(mgtcal_solver_accuracy PRIVATE mgtcal_bench_problems CLI11::CLI11 mgtcal_warnings)
mgtcal_link_allocator(mgtcal_solver_accuracy)
