#include "fuzz_common.hpp"
#include "maskctl/goals/goal_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* d, size_t n) {
  return maskctl::fuzz::guarded([&] {
    maskctl::goals::GoalLimits lim;
    lim.max_list = 1000;
    (void)maskctl::goals::parse_goal_spec(maskctl::fuzz::bytes(d, n), "/nonexistent/fuzz_goals.yaml", 0, lim);
  });
}
