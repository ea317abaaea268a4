// What one control pass spends on its objectives, objective by objective: every goal of a
// shipped spec, its planned route and the body priors, built as `generate --goals` builds them
// (the unconstrained motion of the spec's prompt as the priors' reference), forward and backward
// at batch 1 on one thread, as a controlled sample's every decoder pass and joint-refinement step
// runs them. "all" is evaluate_all over the whole list. Uses models/default (MASKCTL_MODEL
// overrides); the scene specs are objectives/*.yaml.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/control/objectives_for.hpp"
#include "maskctl/control/rigid_bones.hpp"
#include "maskctl/control/route_objective.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/goals/capsule_clearance.hpp"
#include "maskctl/goals/objectives.hpp"
#include "maskctl/model/generator.hpp"
#include "maskctl/model/runtime.hpp"

namespace {

namespace fs = std::filesystem;
using namespace maskctl;

fs::path model_dir() {
  const char* e = std::getenv("MASKCTL_MODEL");
  return e ? fs::path(e) : fs::path(MASKCTL_SOURCE_DIR) / "models/default";
}

struct SpecObjectives {
  std::vector<control::JointObjective> objectives;
  torch::Tensor joints;  // [1, T, 22, 3]: the unconstrained motion, where the optimiser starts
  std::shared_ptr<const goals::CompiledGoals> goals;
};

SpecObjectives build(const std::string& stem) {
  model::configure_runtime(1);
  static model::Generator gen = model::Generator::load(model_dir());
  auto goals = std::make_shared<const goals::CompiledGoals>(goals::compile_goals(fs::path(MASKCTL_SOURCE_DIR) / "objectives" / (stem + ".yaml")));
  model::GenerateOptions go;
  go.seed = 1;
  auto plain = gen.generate({{goals->spec().prompt, goals->spec().length}}, go);
  control::ObjectiveRequest q;
  q.goals = goals;
  q.frames = goals->spec().length;
  q.body.reference = features::joints_to_tensor(plain[0].joints).unsqueeze(0);
  if (control::needs_route(goals->spec())) {
    const auto plan = control::plan_for_goals(*goals, plain[0].joints);
    if (plan.found) {
      q.routes.push_back(plan.pelvis);
      if (plan.loop) q.route_weight = q.loop_weight;
    }
  }
  return {control::objectives_for(q), q.body.reference, goals};
}

void BM_PassObjectives(benchmark::State& st, const std::string& stem, int which) {
  model::configure_runtime(1);
  const SpecObjectives s = build(stem);
  if (which >= int(s.objectives.size())) {
    st.SkipWithError("no such objective");
    return;
  }
  std::vector<control::JointObjective> list = s.objectives;
  if (which >= 0) list = {s.objectives[size_t(which)]};  // -1: every objective on the same joints; -2: as a pass
  for (auto& o : list)
    if (o.begin) o.begin(s.joints);
  std::vector<control::JointObjective> goals, body;
  for (const auto& o : list) (o.body ? body : goals).push_back(o);
  for (auto _ : st) {
    torch::Tensor j = s.joints.clone().requires_grad_(true);
    if (which == -2) {  // as a pass runs them: the rigid view built once, the goals on it, the priors on the raw joints beside it
      const torch::Tensor rigid = control::rigid_view(j);
      (control::evaluate_all(goals, rigid).loss + control::evaluate_all(body, j, rigid).loss).sum().backward();
    } else {
      control::evaluate_all(list, j).loss.sum().backward();
    }
    benchmark::DoNotOptimize(j.grad().data_ptr<float>());
  }
  st.SetLabel(which == -2 ? "a pass: rigid view + all" : which < 0 ? "all" : list[0].name);
}

// The capsule obstacle's clearance alone on the room's scene, each backend (range(0) 0 = fused,
// 1 = libtorch), forward and backward on the room's unconstrained motion (160 frames).
void BM_CapsuleClearance(benchmark::State& st) {
  model::configure_runtime(1);
  static const SpecObjectives s = build("room");
  const auto backend = st.range(0) ? goals::CapsuleClearanceBackend::kLibtorch : goals::CapsuleClearanceBackend::kFused;
  for (auto _ : st) {
    torch::Tensor j = s.joints.clone().requires_grad_(true);
    torch::relu(0.02 - goals::capsule_clearance(s.goals->scene()->obstacle_sdf, j, nullptr, backend)).sum().backward();
    benchmark::DoNotOptimize(j.grad().data_ptr<float>());
  }
  st.SetLabel(st.range(0) ? "libtorch" : "fused");
}
BENCHMARK(BM_CapsuleClearance)->ArgNames({"libtorch"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The rigid goal view alone (control/rigid_bones.hpp: the median bone lengths, then the joints
// re-boned to them), forward and backward on the room's unconstrained motion: controlled
// generation re-bones once for the goals and once in each of the rigidity and acceleration priors.
void BM_RigidView(benchmark::State& st) {
  model::configure_runtime(1);
  static const SpecObjectives s = build("room");
  for (auto _ : st) {
    torch::Tensor j = s.joints.clone().requires_grad_(true);
    control::rigid_view(j).sum().backward();
    benchmark::DoNotOptimize(j.grad().data_ptr<float>());
  }
}
BENCHMARK(BM_RigidView)->Unit(benchmark::kMillisecond)->UseRealTime();

// The four body priors with a fused backend (control/body_prior.hpp: bone lengths, accelerations,
// skating, rigidity), each backend (range(0) 0 = fused, 1 = libtorch), forward and backward on the
// room's unconstrained motion, held to itself, with the rigid view built once as a pass builds it.
void BM_BodyPriors(benchmark::State& st) {
  model::configure_runtime(1);
  static const SpecObjectives s = build("room");
  const auto backend = st.range(0) == 0 ? control::BodyPriorBackend::kFused : control::BodyPriorBackend::kLibtorch;
  const torch::Tensor& ref = s.joints;
  std::vector<control::JointObjective> priors = {control::bone_length_prior(0.02, ref, backend),
                                                 control::acceleration_prior(control::kDataAcceleration999, backend),
                                                 control::skating_prior(ref, backend), control::rigidity_prior(ref, 0.0, backend)};
  for (auto _ : st) {
    torch::Tensor j = s.joints.clone().requires_grad_(true);
    control::evaluate_all(priors, j, control::rigid_view(j)).loss.sum().backward();
    benchmark::DoNotOptimize(j.grad().data_ptr<float>());
  }
  st.SetLabel(st.range(0) == 0 ? "fused" : "libtorch");
}
BENCHMARK(BM_BodyPriors)->ArgNames({"libtorch"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (const std::string stem : {"room", "narrow_gap", "waypoint_path"}) {
    const size_t n = build(stem).objectives.size();
    for (int i = -2; i < int(n); ++i)
      benchmark::RegisterBenchmark(("BM_PassObjectives/" + stem + "/" + (i == -2 ? std::string("pass") : i < 0 ? std::string("all") : std::to_string(i))).c_str(),
                                   [stem, i](benchmark::State& st) { BM_PassObjectives(st, stem, i); })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
