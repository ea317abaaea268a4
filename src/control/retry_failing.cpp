#include "maskctl/control/retry_failing.hpp"

#include <tuple>

namespace maskctl::control {

namespace {

// How far a motion is from its goals, lower first: goals failed, an implausible body, then the
// sum of the failed goals' errors.
std::tuple<int, int, double> shortfall(const ControlReport& r) {
  int failed = 0;
  double error = 0;
  for (const auto& o : r.objectives)
    if (!o.regulariser && !o.met) ++failed, error += o.error;
  return {failed, r.plausible ? 0 : 1, error};
}

}  // namespace

int retry_failing(ControlledGenerator& generator, const std::vector<model::GenerateRequest>& reqs, const model::GenerateOptions& opt,
                  const ControlSchedule& schedule, const ObjectivesOfRows& objectives_of_rows, std::vector<ControlledMotion>& out) {
  if (schedule.retry_iterations_per_step <= schedule.iterations_per_step) return 0;
  std::vector<int64_t> rows;
  for (size_t b = 0; b < out.size(); ++b)
    if (!out[b].report.all_met || !out[b].report.plausible) rows.push_back(int64_t(b));
  if (rows.empty()) return 0;
  ControlSchedule retry = schedule;
  retry.iterations_per_step = schedule.retry_iterations_per_step;
  retry.retry_iterations_per_step = 0;
  if (schedule.retry_final_iterations > 0) retry.final_iterations = schedule.retry_final_iterations;
  std::vector<model::GenerateRequest> again_reqs;
  for (int64_t r : rows) again_reqs.push_back(reqs[size_t(r)]);
  std::vector<ControlledMotion> again = generator.generate(again_reqs, opt, retry, objectives_of_rows(rows));
  for (size_t i = 0; i < rows.size(); ++i) {
    ControlledMotion& kept = out[size_t(rows[i])];
    const ControlReport first = kept.report, second = again[i].report;
    if (shortfall(second) < shortfall(first)) kept = std::move(again[i]);
    // The sample cost both runs, whichever it keeps.
    ControlReport& r = kept.report;
    r.retried = true;
    r.logits_iterations = first.logits_iterations + second.logits_iterations;
    r.final_iterations = first.final_iterations + second.final_iterations;
    r.decoder_passes = first.decoder_passes + second.decoder_passes;
    r.refinement_iterations = first.refinement_iterations + second.refinement_iterations;
    r.seconds_unmasking = first.seconds_unmasking + second.seconds_unmasking;
    r.seconds_final = first.seconds_final + second.seconds_final;
    r.seconds_fit = first.seconds_fit + second.seconds_fit;
    r.skeleton_fits = first.skeleton_fits + second.skeleton_fits;
  }
  return again.empty() ? 0 : again[0].report.decoder_passes;
}

}  // namespace maskctl::control
