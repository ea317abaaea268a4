# Speed targets live here (Google Benchmark), never in timed tests. tools/bench.sh runs them and
# writes bench/results/NAME.json (Google Benchmark's JSON) and NAME.md (the command, the machine).
find_package(benchmark REQUIRED)

function(maskctl_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE maskctl benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE MASKCTL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

maskctl_bench(bench_skeleton bench_skeleton.cpp)
if(MASKCTL_WITH_GEOMETRY AND MASKCTL_WITH_TORCH)
  maskctl_bench(bench_sdf bench_sdf.cpp)
  maskctl_bench(bench_control bench_control.cpp)
endif()
if(MASKCTL_WITH_TORCH)
  maskctl_bench(bench_model bench_model.cpp)
endif()
