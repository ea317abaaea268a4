#include "maskctl/control/controlled_generator.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <tuple>

#include "maskctl/control/body_prior.hpp"
#include "maskctl/control/des.hpp"
#include "maskctl/control/lbfgs.hpp"
#include "maskctl/control/rigid_bones.hpp"
#include "maskctl/control/snap_to_targets.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/features/joint_tensor.hpp"
#include "maskctl/model/runtime.hpp"

namespace maskctl::control {
using torch::indexing::Slice;
using Clock = std::chrono::steady_clock;

ControlSchedule ControlSchedule::reference() {
  ControlSchedule s;
  s.iterations_per_step = 100;
  s.final_iterations = 600;
  s.lr = 6e-2;
  s.final_lr = 6e-2;
  s.lr_end_ratio = 1.0;
  return s;
}

std::string ControlSchedule::Validate() const {
  if (iterations_per_step < 0 || iterations_per_step > 100000) return "iterations per step must be in 0..100000";
  if (retry_iterations_per_step < 0 || retry_iterations_per_step > 100000) return "retry iterations per step must be in 0..100000";
  if (retry_final_iterations < 0 || retry_final_iterations > 100000) return "the retry's final iterations must be in 0..100000";
  if (final_iterations < 0 || final_iterations > 100000) return "final iterations must be in 0..100000";
  if (!(lr > 0 && std::isfinite(lr)) || !(final_lr > 0 && std::isfinite(final_lr))) return "learning rates must be positive";
  if (!(tau > 0 && std::isfinite(tau))) return "tau must be positive";
  if (!(lr_end_ratio > 0 && lr_end_ratio <= 1)) return "the learning-rate end ratio must be in (0, 1]";
  if (fit_rounds < 0 || fit_rounds > 100 || fit_round_iterations < 0 || fit_round_iterations > 100000)
    return "fit rounds must be in 0..100 and their iterations in 0..100000";
  if (!(fit_round_lr_ratio > 0 && fit_round_lr_ratio <= 1) || !(fit_round_failing_lr_ratio > 0 && fit_round_failing_lr_ratio <= 1))
    return "the fit rounds' learning-rate ratios must be in (0, 1]";
  if (!(fit_round_body_scale >= 1 && fit_round_body_scale <= 1000)) return "the fit rounds' body scale must be in 1..1000";
  if (skating_round_iterations < 0 || skating_round_iterations > 100000) return "skating round iterations must be in 0..100000";
  if (!(skating_round_weight >= 0 && std::isfinite(skating_round_weight))) return "the skating round's weight must be >= 0";
  if (skating_round_checks < 1 || skating_round_checks > 1000) return "the skating round's checks must be in 1..1000";
  if (!(skating_round_lr_ratio > 0 && skating_round_lr_ratio <= 1)) return "the skating round's learning-rate ratio must be in (0, 1]";
  if (!(fit_snap_m >= 0 && std::isfinite(fit_snap_m))) return "the fit's snap distance must be >= 0 metres";
  if (auto why = refinement.Validate(); !why.empty()) return why;
  if (first_refinement_iterations < 0 || first_refinement_iterations > 100000) return "the first joint refinement's iterations must be in 0..100000";
  return "";
}

double ControlSchedule::lr_at(double base, int it, int iterations) const {
  const double progress = iterations > 1 ? double(it) / double(iterations - 1) : 0.0;
  return base * (lr_end_ratio + (1 - lr_end_ratio) * 0.5 * (1 + std::cos(M_PI * progress)));
}

std::string ControlReport::one_line() const {
  std::ostringstream s;
  s << (all_met ? "all goals met" : "NOT all goals met") << (plausible ? "" : ", body implausible (bent or too fast)") << ";";
  for (const auto& o : objectives) {
    s << " " << o.name << ": " << (o.regulariser ? "prior" : o.met ? "pass" : "FAIL") << " (error " << o.error;
    if (o.worst != o.error) s << ", worst " << o.worst;
    s << ");";
  }
  s << " " << logits_iterations << " logits + " << final_iterations << " embedding iterations, " << decoder_passes << " decoder passes, ";
  if (refinement_iterations) s << refinement_iterations << " joint refinement iterations, ";
  if (regularized) s << "Logits Regularizer, ";
  if (retried) s << "retried with logits steps, ";
  s << seconds_unmasking << " s unmasking + " << seconds_final << " s final (" << skeleton_fits << " skeleton fits: " << seconds_fit << " s)";
  return s.str();
}

nlohmann::json ControlReport::to_json() const {
  nlohmann::json goals = nlohmann::json::array();
  for (const auto& o : objectives) goals.push_back({{"name", o.name}, {"loss", o.loss}, {"error", o.error}, {"worst", o.worst}, {"met", o.met}, {"regulariser", o.regulariser}});
  return {{"objectives", goals},
          {"all_met", all_met},
          {"plausible", plausible},
          {"logits_iterations", logits_iterations},
          {"final_iterations", final_iterations},
          {"decoder_passes", decoder_passes},
          {"refinement_iterations", refinement_iterations},
          {"regularizer", regularized},
          {"retried", retried},
          {"seconds_unmasking", seconds_unmasking},
          {"seconds_final", seconds_final},
          {"seconds_fit", seconds_fit},
          {"skeleton_fits", skeleton_fits}};
}

ControlledGenerator::ControlledGenerator(model::Generator& generator) : g_(generator) {
  for (auto* m : std::initializer_list<torch::nn::Module*>{g_.tokenizer.model.get(), g_.masked.model.get(), g_.residual.model.get(),
                                                          g_.regularizer.model ? g_.regularizer.model.get() : nullptr})
    if (m)
      for (auto& p : m->parameters())
        if (p.requires_grad()) p.set_requires_grad(false);  // written once: samples on other threads read it
}

namespace {

// Runs the objectives' begin hooks once per generation, on the joints the optimiser starts from.
template <class Decode>
void begin_once(const torch::Tensor& x, const std::vector<JointObjective>& objectives, Decode joints_of, bool& begun) {
  if (begun) return;
  begun = true;
  // Decoding draws Gumbel noise in the logits stage: only when a hook needs the joints.
  if (std::any_of(objectives.begin(), objectives.end(), [](const JointObjective& o) { return bool(o.begin); })) {
    torch::NoGradGuard ng;
    const torch::Tensor start = joints_of(x);
    for (const auto& o : objectives)
      if (o.begin) o.begin(start);
  }
}

// AdamW on `x` (betas 0.5, 0.9 as the reference) against the objectives of the joints that
// `joints_of(x)` decodes (one decoder pass forward and backward per iteration); stops early once
// every objective of every row is met. Returns the iterations run.
template <class Decode, class Evaluate>
int optimise(torch::Tensor& x, double lr, const ControlSchedule& schedule, int iterations, const std::vector<JointObjective>& objectives,
             Decode joints_of, bool& begun, Evaluate evaluate) {
  int done = 0;
  if (iterations == 0 || objectives.empty()) return done;
  begin_once(x, objectives, joints_of, begun);
  torch::AutoGradMode grad(true);
  x = x.detach().clone().requires_grad_(true);
  torch::optim::AdamW adam({x}, torch::optim::AdamWOptions(lr).betas({0.5, 0.9}).weight_decay(1e-6));
  auto& group_lr = static_cast<torch::optim::AdamWOptions&>(adam.param_groups()[0].options());
  for (int it = 0; it < iterations; ++it) {
    group_lr.lr(schedule.lr_at(lr, it, iterations));
    CombinedValue v = evaluate(x);
    if (schedule.early_stop && v.converged.all().item<bool>()) break;
    adam.zero_grad();
    v.loss.sum().backward();
    adam.step();
    ++done;
  }
  x = x.detach();
  return done;
}

// Every objective's joint targets merged into one set for B samples of F frames; undefined where
// none has any. A later objective's target wins where two place the same entry. Planned targets
// (routes) count only with `with_plans`.
JointTargets control_targets(const std::vector<JointObjective>& objectives, int64_t B, int64_t F, bool with_plans) {
  JointTargets t;
  for (const auto& o : objectives) {
    if (o.planned_targets && !with_plans) continue;
    if (!o.targets.mask.defined() || !o.targets.mask.any().item<bool>()) continue;
    if (o.targets.position.size(1) != F || o.targets.mask.size(1) != F)
      throw Error("objective '" + o.name + "': its joint targets have " + std::to_string(o.targets.mask.size(1)) + " frames, the motion " +
                  std::to_string(F));
    const torch::Tensor p = o.targets.position.to(torch::kFloat).expand({B, F, 22, 3}), m = o.targets.mask.expand({B, F, 22});
    if (!t.mask.defined()) t = {torch::zeros({B, F, 22, 3}), torch::zeros({B, F, 22}, torch::kBool)};
    t.position = torch::where(m.unsqueeze(-1), p, t.position);
    t.mask = t.mask | m;
  }
  return t;
}

// How good a fitted sample is, lower first: goals failed, body implausible, residual.
struct RoundScore {
  bool goals_failed = true, implausible = true;
  double residual = 1e9;
  bool operator<(const RoundScore& o) const {
    return std::tie(goals_failed, implausible, residual) < std::tie(o.goals_failed, o.implausible, o.residual);
  }
};

}  // namespace

std::vector<ControlledMotion> ControlledGenerator::generate(const std::vector<model::GenerateRequest>& reqs, const model::GenerateOptions& asked,
                                                            const ControlSchedule& schedule, const std::vector<JointObjective>& objectives) {
  model::GenerateOptions opt = asked;
  opt.cfg = opt.cfg_or(model::kCfgUnderGoals);
  if (auto why = schedule.Validate(); !why.empty()) throw Error("control schedule: " + why);
  if (auto why = opt.Validate(); !why.empty()) throw Error("generate: " + why);
  if (reqs.empty()) return {};
  const int F = reqs[0].frames;
  for (const auto& r : reqs)
    if (r.frames != F) throw Error("controlled generation: every request needs the same length (objectives are defined on that many frames)");
  if (auto why = g_.check_frames(F); !why.empty()) throw Error("controlled generation: " + why);
  torch::NoGradGuard ng;
  // One sample's hundreds of batch-1 passes run on one intra-op thread: a second thread makes a pass
  // slower, not faster (BM_ControlPassParts threads:2), the decoder's dilated kernels take oneDNN
  // only on one (model/conv1d.hpp), and beside other work on the cores the threads' waits for each
  // other made a `generate --goals` stage 45x slower. The skeleton fits keep their own threads.
  model::ScopedThreadCap cap(reqs.size() == 1 || int(reqs.size()) <= opt.single_thread_max_batch ? 1 : 0);
  auto t0 = Clock::now();
  auto& M = g_.masked.model;
  auto& R = g_.residual.model;
  auto& tok = g_.tokenizer;
  const auto& c = M->config();
  const int64_t B = int64_t(reqs.size()), K = c.codes, Q = c.quantizers;
  const int64_t N = (F + model::kFramesPerToken - 1) / model::kFramesPerToken;  // enough tokens to cover F frames
  at::Generator gen = at::detail::createCPUGenerator(opt.seed);
  std::vector<ControlledMotion> out(reqs.size());
  model::EncodedPrompts prompts = model::encode_prompts(g_.masked, reqs);
  for (size_t i = 0; i < reqs.size(); ++i) {
    out[i].motion.prompt = reqs[i].prompt;
    out[i].motion.tokens = int(N);
    out[i].motion.unknown_words = prompts.unknown_words[i];
    out[i].motion.mapped_words = prompts.mapped_words[i];
    out[i].motion.follows_text = prompts.follows_text[i] != 0;
  }
  const torch::Tensor pad = torch::zeros({B, N}, torch::kBool);
  const int k = model::top_k_count(opt.topk_ratio, K);
  const torch::Tensor C0 = tok.model->quantizer->codebook(0);
  const torch::Tensor code_rows = M->token_emb->weight.narrow(0, 0, K);  // [K, d]
  auto crop = [F](const torch::Tensor& j) { return j.narrow(1, 0, F); };
  auto decode = [&](const torch::Tensor& e) { return crop(decode_joints(tok, e)); };
  // Goals see the decoded joints on a rigid body (control/rigid_bones.hpp) with each bone at its
  // median length over the motion (held fixed in the gradient), the lengths the skeleton fit will
  // give it (BoneLengths::kPerMotion): stretching a bone on a few frames moves no goal, and what
  // the goals see is close to what is written. The body priors see the raw joints.
  // In the fit rounds `scaled` weighs body_scale x; the rest of the body priors stay in `unscaled`.
  std::vector<JointObjective> goals_only, scaled, unscaled;
  const bool all_scaled = schedule.fit_round_scaling == FitRoundScaling::kEveryBodyPrior;
  for (const auto& o : objectives) (!o.body ? goals_only : (all_scaled || o.repairs_body) ? scaled : unscaled).push_back(o);
  const bool goals_see_rigid = schedule.rigid_goals && opt.fit_skeleton;
  auto goal_view = [&](const torch::Tensor& raw) {
    if (!goals_see_rigid) return raw;  // raw outputs are judged raw
    return rigid_view(raw);
  };
  // The rigid view of `raw` where the goals see it (built once a pass, shared with the priors that
  // re-bone: JointObjective::evaluate_rigid), else undefined.
  auto rigid_of = [&](const torch::Tensor& seen) { return goals_see_rigid ? seen : torch::Tensor(); };
  // The goals on the goal view of the raw joints, moved by `shift` (the fit's displacement) where
  // given; the body priors on `raw` at `body_scale` x their weight.
  auto evaluate_split = [&](const torch::Tensor& raw, const torch::Tensor& shift, double body_scale) {
    const torch::Tensor seen = goal_view(raw);
    CombinedValue v = evaluate_all(goals_only, shift.defined() ? seen + shift : seen);
    if (scaled.empty() && unscaled.empty()) return v;
    CombinedValue w = evaluate_all(scaled, raw, rigid_of(seen));
    if (!unscaled.empty()) {
      const CombinedValue u = evaluate_all(unscaled, raw, rigid_of(seen));
      w = CombinedValue{body_scale * w.loss + u.loss, w.met, w.converged & u.converged, w.plausible & u.plausible};
    } else {
      w.loss = body_scale * w.loss;
    }
    return CombinedValue{v.loss + w.loss, v.met, v.converged & w.converged, w.plausible};
  };
  auto evaluate_raw = [&](const torch::Tensor& raw) { return evaluate_split(raw, torch::Tensor(), 1.0); };
  int logits_iterations = 0;
  bool begun = false;  // the objectives' begin hooks ran
  torch::Tensor soft;  // the last step's optimised distribution over the codes, Gumbel-perturbed
  model::UnmaskingHooks hooks;
  // The Logits Regularizer's control signal (METHOD.md 4.1), rebuilt at every step from the motion
  // the step's partially masked tokens decode to.
  JointTargets control = control_targets(objectives, B, F, schedule.regularizer_on_routes);
  auto& reg = g_.regularizer.model;
  if (control.mask.defined() && reg && g_.regularizer.pelvis_only())
    control.mask = control.mask & (torch::arange(22) == 0).view({1, 1, 22});
  // Samples without a controlled entry keep the base's logits (forward_embedded's `steered`).
  const torch::Tensor steered = control.mask.defined() ? control.mask.flatten(1).any(1) : torch::Tensor();
  const bool regularized = schedule.regularizer && reg && steered.defined() && steered.any().item<bool>();
  torch::Tensor signal;
  // Kept positions enter softly, as the last optimised distribution over the codes (5.1).
  hooks.embed = [&](const torch::Tensor& ids, const torch::Tensor& is_mask) {
    torch::Tensor emb = M->embed(ids);
    if (regularized) {
      const torch::Tensor current = crop(decode_joints(tok, model::partial_code_embedding(ids, ~is_mask & ~pad, C0, pad)));
      signal = model::control_signal(control.position, control.mask, current);
    }
    return soft.defined() ? torch::where(is_mask.unsqueeze(-1), emb, torch::matmul(soft, code_rows)) : emb;
  };
  // CFG runs both passes under the same signal; only the text is dropped (METHOD.md 4.2).
  if (regularized)
    hooks.forward = [&](const torch::Tensor& emb, const torch::Tensor& text, const torch::Tensor& p) {
      const int64_t copies = emb.size(0) / B;
      if (copies > 1 && schedule.regularizer_guidance == RegularizerGuidance::kOutsideGuidance)
        return reg->forward_outside_guidance(*M, emb, text, p, signal, steered);
      const torch::Tensor s = copies == 1 ? signal : signal.repeat({copies, 1, 1});
      return reg->forward_embedded(*M, emb, text, p, s, copies == 1 ? steered : steered.repeat({copies}));
    };
  if (schedule.iterations_per_step > 0)
    hooks.logits = [&](torch::Tensor& logits) {
      auto decode_soft = [&](const torch::Tensor& l) {
        return crop(decode_joints(tok, expected_embedding(l, C0, schedule.tau, gumbel_like(l, gen), pad)));
      };
      logits_iterations += optimise(logits, schedule.lr, schedule, schedule.iterations_per_step, objectives, decode_soft, begun,
                                    [&](const torch::Tensor& l) { return evaluate_raw(decode_soft(l)); });
    };
  hooks.after_step = [&](const torch::Tensor& logits) { soft = torch::softmax(logits / schedule.tau + gumbel_like(logits, gen), -1); };
  const model::UnmaskedTokens u = model::unmask_tokens(M, prompts, std::vector<int64_t>(size_t(B), N), opt, gen, hooks);
  const torch::Tensor& logits = u.logits;
  const torch::Tensor& ids = u.ids;
  auto t1 = Clock::now();
  // Residual layers on the base codes: with a final stage, the argmax of the optimised logits and
  // argmax residual codes (5.2); without one, the sampled codes as in plain generation.
  const bool final_stage = schedule.final_iterations > 0 && !objectives.empty();
  torch::Tensor codes = torch::zeros({B, N, Q}, torch::kLong);
  codes.index_put_({Slice(), Slice(), 0}, final_stage ? logits.argmax(-1) : ids);
  model::fill_residual_layers(R, codes, prompts.words, pad, opt.cfg_residual, [&](const torch::Tensor& l) {
    return final_stage ? l.argmax(-1) : model::sample_tokens(model::top_k_filter(l, k), opt.temperature, gen);
  });
  torch::Tensor latent;
  int final_iterations = 0;
  if (final_stage) {
    torch::Tensor residual_codes = codes.clone();
    residual_codes.index_put_({Slice(), Slice(), 0}, -1);  // -1 contributes nothing
    torch::Tensor rest = tok.model->quantizer->embed(residual_codes).transpose(1, 2);
    latent = expected_embedding(logits, C0, 1.0, torch::Tensor(), pad) + rest;
    if (schedule.final_solver == FinalSolver::kLbfgs) {
      begin_once(latent, objectives, decode, begun);
      LbfgsOptions lo;
      lo.max_evaluations = schedule.final_iterations;
      final_iterations = minimise_lbfgs(latent, [&](const torch::Tensor& e) {
                           CombinedValue v = evaluate_raw(decode(e));
                           return LbfgsValue{v.loss.sum(), schedule.early_stop && v.converged.all().item<bool>()};
                         }, lo).evaluations;
    } else {
      final_iterations = optimise(latent, schedule.final_lr, schedule, schedule.final_iterations, objectives, decode, begun,
                                  [&](const torch::Tensor& e) { return evaluate_raw(decode(e)); });
    }
  } else {
    latent = tok.model->quantizer->embed(codes).transpose(1, 2);
  }
  torch::Tensor joints = decode(latent).detach().contiguous();
  // The goals are judged on what is written: the motion fitted to a fixed skeleton. The fit moves
  // joints where the network bent a bone, which can undo a goal met on the raw joints; then the
  // embeddings are optimised again against raw + (fit - raw), the fit's displacement held fixed,
  // and the motion refitted, for up to `fit_rounds` rounds.
  // Entries an objective pins weigh kPinWeight more in the fit.
  constexpr float kPinWeight = 50.f;
  constexpr int kSnapSpreadFrames = 8;  // 0.4 s at 20 fps: the snap's displacement fades over it
  torch::Tensor pins;
  for (const auto& o : objectives)
    if (o.pins.defined()) {
      torch::Tensor p = o.pins.to(torch::kFloat).expand({B, F, 22});
      pins = pins.defined() ? torch::maximum(pins, p) : p;
    }
  // Fits every row of `j` into `out` and returns the fitted joints.
  // Pinned joints enter the fit where the goals saw them (the rigid goal view), so a target met
  // there is met by the fit too (HSI-1's head was 2-3 mm off otherwise); a placed target within
  // fit_snap_m enters as itself (snap_to_targets); the rest as decoded.
  torch::Tensor last_raw;  // what fit_all last fitted
  const JointTargets placed = schedule.fit_snap_m > 0 ? control_targets(objectives, B, F, false) : JointTargets{};
  double seconds_fit = 0;
  int skeleton_fits = 0;
  auto fit_all = [&](const torch::Tensor& raw, bool lock_feet = false) {
    const auto fit_start = Clock::now();
    ++skeleton_fits;
    last_raw = raw;
    torch::Tensor j = pins.defined() ? torch::where(pins.unsqueeze(-1) > 0, goal_view(raw), raw) : raw;
    if (placed.mask.defined()) j = snap_to_targets(j, placed, schedule.fit_snap_m, kSnapSpreadFrames);
    for (int64_t b = 0; b < B; ++b) {
      auto& m = out[size_t(b)];
      m.motion.codes = codes[b];
      m.motion.joints = features::joints_from_tensor(j[b]);
      model::GenerateOptions o = opt;
      o.fit.foot_lock.enabled = o.fit.foot_lock.enabled || lock_feet;
      if (pins.defined()) {
        torch::Tensor w = (1 + kPinWeight * pins[b]).contiguous();
        o.fit.weights.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
      }
      model::fit_output_skeleton(m.motion, o);
    }
    torch::Tensor fitted = j.clone();
    for (int64_t b = 0; b < B; ++b)
      if (out[size_t(b)].motion.fit) fitted[b].copy_(features::joints_to_tensor(out[size_t(b)].motion.joints));
    seconds_fit += std::chrono::duration<double>(Clock::now() - fit_start).count();
    return fitted;
  };
  torch::Tensor fitted = fit_all(joints);
  torch::Tensor limit;  // [B] metres, the plausible fit residual
  for (const auto& o : objectives)
    if (o.fit_residual_limit.defined()) limit = limit.defined() ? torch::minimum(limit, o.fit_residual_limit) : o.fit_residual_limit;
  auto score = [&](const torch::Tensor& f) {
    torch::NoGradGuard ng;
    const CombinedValue all = evaluate_all(objectives, f);
    std::vector<RoundScore> sc(static_cast<size_t>(B));
    for (int64_t b = 0; b < B; ++b) {
      const auto& fit = out[size_t(b)].motion.fit;
      RoundScore& r = sc[size_t(b)];
      r.goals_failed = !all.met[b].item<bool>();
      r.residual = fit ? fit->max_residual_m : 0;
      r.implausible = (limit.defined() && fit && r.residual > limit[b].item<double>()) || !all.plausible[b].item<bool>();
    }
    return sc;
  };
  std::vector<RoundScore> best = score(fitted);
  std::vector<ControlledMotion> best_out = out;
  torch::Tensor best_joints = fitted.clone(), best_raw = last_raw.clone();
  // The embeddings each sample's best decodes from, where it came from the decoder (not from the
  // joint refinement).
  torch::Tensor best_latent = final_stage ? latent.detach().clone() : torch::Tensor();
  std::vector<uint8_t> best_from_latent(static_cast<size_t>(B), final_stage ? 1 : 0);
  // Each sample keeps `f` (just fitted into `out`, decoded from `from` where given) where
  // `accept(b, its score, the best so far)`. Returns whether any sample kept it.
  auto keep_where = [&](const torch::Tensor& f, auto accept, const torch::Tensor& from = {}) {
    const std::vector<RoundScore> now = score(f);
    bool kept = false;
    for (int64_t b = 0; b < B; ++b)
      if (accept(b, now[size_t(b)], best[size_t(b)])) {
        kept = true;
        best[size_t(b)] = now[size_t(b)];
        best_out[size_t(b)] = out[size_t(b)];
        best_joints[b].copy_(f[b]);
        best_raw[b].copy_(last_raw[b]);
        best_from_latent[size_t(b)] = from.defined();
        if (from.defined()) best_latent[b].copy_(from[b]);
      }
    return kept;
  };
  // ... where it scores better and `take` allows.
  auto keep_better = [&](const torch::Tensor& f, auto take, const torch::Tensor& from = {}) {
    return keep_where(f, [&](int64_t b, const RoundScore& now, const RoundScore& was) { return take(b, now) && now < was; }, from);
  };
  // Goals the decoder could not reach: move the joints themselves, refit, keep what scores better
  // with a plausible body (a goal met by bending the body, such as HSI-2's head under a barrier
  // without a crouch, stays failed); again from the refit where the fit's small moves undid a goal.
  // Tried first right after the final stage (where it meets the goals, no fit round is needed),
  // and again after the fit rounds, from their best.
  int refinement_iterations = 0;
  auto refine_failing = [&](int iterations) {
    JointRefinementJob job = schedule.refinement;
    job.iterations = iterations;
    for (int round = 0; final_stage && opt.fit_skeleton && job.iterations > 0 && round < job.rounds; ++round) {
      std::vector<uint8_t> failing(static_cast<size_t>(B));
      for (int64_t b = 0; b < B; ++b) failing[size_t(b)] = best[size_t(b)].goals_failed;
      const torch::Tensor rows = torch::tensor(failing).to(torch::kBool);
      if (!rows.any().item<bool>()) return;
      JointRefinementJob::Result r = job.Run(best_joints, rows, goals_only);
      refinement_iterations += r.iterations;
      // The fit rounds go on from the network's motion (`joints`), not the refined one.
      // Nothing kept: the next round would start from the same joints and, being deterministic,
      // end in the same rejected refit (on the main job's path it ran all three, 1,800 steps).
      // A refit of a refit lowers the residual by ever less (the fit is not idempotent on a bent
      // body: 8.2 -> 1.7 -> 0.7 -> 0.35 cm ... on the tiny model), so only a round that meets a goal,
      // makes a bent body plausible, or takes a millimetre off the residual, counts as kept; otherwise a goal that cannot be met
      // ran every round for sub-millimetre gains.
      constexpr double kResidualGainM = 1e-3;
      const bool kept = keep_where(fit_all(r.joints), [&](int64_t b, const RoundScore& now, const RoundScore& was) {
        const auto verdict = std::tie(now.goals_failed, now.implausible), before = std::tie(was.goals_failed, was.implausible);
        return failing[size_t(b)] && !now.implausible && (verdict < before || (verdict == before && now.residual < was.residual - kResidualGainM));
      });
      if (!kept) return;
    }
  };
  refine_failing(std::min(schedule.refinement.iterations, schedule.first_refinement_iterations));
  for (int round = 0; final_stage && opt.fit_skeleton && round < schedule.fit_rounds; ++round) {
    const bool goals_hold = std::none_of(best.begin(), best.end(), [](const RoundScore& r) { return r.goals_failed; });
    if (goals_hold && std::none_of(best.begin(), best.end(), [](const RoundScore& r) { return r.implausible; })) break;
    const double body_scale = goals_hold ? schedule.fit_round_body_scale : 1.0;
    // Body priors see the raw joints; the goals their goal view moved by the fit's displacement.
    const torch::Tensor shift = fitted - goal_view(joints);
    const double lr_ratio = goals_hold ? schedule.fit_round_lr_ratio : schedule.fit_round_failing_lr_ratio;
    final_iterations += optimise(latent, schedule.final_lr * lr_ratio, schedule, schedule.fit_round_iterations, objectives,
                                 decode, begun, [&](const torch::Tensor& e) {
                                   return evaluate_split(decode(e), shift, body_scale);
                                 });
    joints = decode(latent).detach().contiguous();
    fitted = fit_all(joints);
    keep_better(fitted, [](int64_t, const RoundScore&) { return true; }, latent);
  }
  refine_failing(schedule.refinement.iterations);
  // The skating round (ControlSchedule::skating_round_iterations), from each sample's best.
  std::vector<uint8_t> polish(static_cast<size_t>(B));
  for (int64_t b = 0; b < B; ++b)
    polish[size_t(b)] = best_from_latent[size_t(b)] && !best[size_t(b)].goals_failed && !best[size_t(b)].implausible;
  if (final_stage && opt.fit_skeleton && schedule.skating_round_iterations > 0 && std::count(polish.begin(), polish.end(), 1) > 0) {
    JointObjective feet = skating_prior();
    feet.weight = schedule.skating_round_weight;
    std::vector<JointObjective> body = scaled;
    body.insert(body.end(), unscaled.begin(), unscaled.end());
    body.push_back(feet);
    const torch::Tensor shift = best_joints - goal_view(best_raw);
    torch::Tensor x = best_latent.clone();
    // In `skating_round_checks` parts, each refitted and kept where it is better: feet that stop
    // sliding pull at the goals' margins, and the last iterate may have crossed one that an
    // earlier one had not.
    const int checks = std::max(1, std::min(schedule.skating_round_checks, schedule.skating_round_iterations));
    for (int c = 0; c < checks; ++c) {
      const int n = schedule.skating_round_iterations * (c + 1) / checks - schedule.skating_round_iterations * c / checks;
      final_iterations += optimise(x, schedule.final_lr * schedule.skating_round_lr_ratio, schedule, n, objectives, decode, begun,
                                   [&](const torch::Tensor& e) {
                                     const torch::Tensor raw = decode(e);
                                     const torch::Tensor seen = goal_view(raw);
                                     const CombinedValue v = evaluate_all(goals_only, seen + shift),
                                                         w = evaluate_all(body, raw, rigid_of(seen));
                                     return CombinedValue{v.loss + w.loss, v.met, v.converged & w.converged, w.plausible};
                                   });
      const torch::Tensor polished = fit_all(decode(x).detach().contiguous());
      const torch::Tensor before = feet.evaluate(best_joints).loss, after = feet.evaluate(polished).loss;
      keep_where(polished, [&](int64_t b, const RoundScore& now, const RoundScore&) {
        return polish[size_t(b)] && !now.goals_failed && !now.implausible && after[b].item<double>() < before[b].item<double>();
      }, x);
    }
  }
  // Samples whose best is the joint refinement's are not decoded, so the skating round cannot
  // reach them: their joints take the round's prior through the refinement instead, beside the
  // goals, and keep the refit where every goal still holds, the body stays plausible and the
  // feet skate less. Refined samples on the obstacle course skated 1.4x the unconstrained motion.
  std::vector<uint8_t> refined(static_cast<size_t>(B));
  for (int64_t b = 0; b < B; ++b)
    refined[size_t(b)] = !best_from_latent[size_t(b)] && !best[size_t(b)].goals_failed && !best[size_t(b)].implausible;
  if (final_stage && opt.fit_skeleton && schedule.skating_round_iterations > 0 && schedule.refinement.iterations > 0 &&
      std::count(refined.begin(), refined.end(), 1) > 0) {
    JointObjective feet = skating_prior();
    feet.weight = schedule.skating_round_weight;
    // The feet stay at their heights (within 5 mm): moved freely, they rose above the contact
    // height to stop counting as planted instead of stopping their slide (both feet 8 cm up on
    // the obstacle course; 5.7 cm with every body prior added instead).
    JointObjective level = foot_height_prior(best_joints);
    level.weight = schedule.skating_round_weight;
    std::vector<JointObjective> with_feet = goals_only;
    with_feet.push_back(feet);
    with_feet.push_back(level);
    JointRefinementJob job = schedule.refinement;
    job.iterations = schedule.skating_round_iterations;
    const JointRefinementJob::Result r = job.Run(best_joints, torch::tensor(refined).to(torch::kBool), with_feet);
    refinement_iterations += r.iterations;
    const torch::Tensor polished = fit_all(r.joints);
    const torch::Tensor before = feet.evaluate(best_joints).loss, after = feet.evaluate(polished).loss;
    keep_where(polished, [&](int64_t b, const RoundScore& now, const RoundScore&) {
      return refined[size_t(b)] && !now.goals_failed && !now.implausible && after[b].item<double>() < before[b].item<double>();
    });
  }
  if (final_stage && opt.fit_skeleton && schedule.lock_feet_where_goals_hold && !opt.fit.foot_lock.enabled)
    // Not worse in goals or plausibility; a body already bent takes the lock only where it bends it no further.
    keep_where(fit_all(best_raw.clone(), true), [](int64_t, const RoundScore& now, const RoundScore& was) {
      return now.goals_failed <= was.goals_failed && now.implausible <= was.implausible && (!was.implausible || now.residual <= was.residual);
    });
  out = best_out;
  fitted = best_joints;
  joints = fitted;
  auto t2 = Clock::now();
  ControlReport shared;
  shared.logits_iterations = logits_iterations;
  shared.final_iterations = final_iterations;
  shared.decoder_passes = logits_iterations + final_iterations;
  shared.refinement_iterations = refinement_iterations;
  shared.regularized = regularized;
  shared.seconds_unmasking = std::chrono::duration<double>(t1 - t0).count();
  shared.seconds_final = std::chrono::duration<double>(t2 - t1).count();
  shared.seconds_fit = seconds_fit;
  shared.skeleton_fits = skeleton_fits;
  std::vector<ObjectiveValue> values;
  for (const auto& o : objectives) values.push_back(o.evaluate(joints));
  for (int64_t b = 0; b < B; ++b) {
    auto& m = out[size_t(b)];
    m.report = shared;
    m.report.all_met = true;
    m.report.plausible = !best[size_t(b)].implausible;
    for (size_t o = 0; o < objectives.size(); ++o) {
      const ObjectiveValue& v = values[o];
      const double error = v.error[b].item<double>();
      ObjectiveReport r{objectives[o].name, v.loss[b].item<double>(), error, v.worst.defined() ? v.worst[b].item<double>() : error,
                        v.met[b].item<bool>()};
      r.regulariser = objectives[o].regulariser;
      if (!r.regulariser) m.report.all_met = m.report.all_met && r.met;
      m.report.objectives.push_back(r);
    }
  }
  return out;
}

}  // namespace maskctl::control
