#include "maskctl/evaluation/regularizer_steering.hpp"

#include <chrono>
#include <iomanip>
#include <random>
#include <sstream>

#include "maskctl/control/des.hpp"
#include "maskctl/control/train_regularizer.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/data/dataset_file.hpp"
#include "maskctl/evaluation/clip_sampler.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/maskgit.hpp"
#include "maskctl/model/token_data.hpp"
#include "maskctl/model/train_transformer.hpp"

namespace maskctl::evaluation {
using torch::indexing::Slice;

std::string RegularizerSteeringOptions::Validate() const {
  if (split != "train" && split != "val" && split != "test") return "--split must be train, val or test";
  if (mask_ratios.empty()) return "--mask-ratios: give at least one";
  for (double r : mask_ratios)
    if (!(r >= 0 && r <= 1)) return "--mask-ratios: each must be in [0, 1]";
  if (!(cfg >= 1)) return "--cfg must be >= 1";
  if (batches < 1 || batch < 1) return "--batches and --batch must be >= 1";
  return "";
}

std::string EvalRegularizerJob::Validate() const {
  if (!std::filesystem::exists(model / "control.ckpt"))
    return (model / "control.ckpt").string() + ": no Logits Regularizer in this model folder (train one with `maskctl train control`)";
  return options.Validate();
}

namespace {

// The clip's codes with round(length * ratio) of its real positions, drawn at random, masked.
torch::Tensor mask_fraction(const torch::Tensor& ids, const torch::Tensor& pad, const torch::Tensor& lengths, double ratio, int64_t mask_id) {
  const torch::Tensor count = torch::round(lengths.to(torch::kFloat) * ratio).to(torch::kLong);
  return torch::where(model::random_positions(pad, count), torch::full_like(ids, mask_id), ids);
}

}  // namespace

RegularizerSteering measure_regularizer_steering(model::Generator& g, const model::MotionData& data, const model::Vocabulary& vocabulary,
                                                 const RegularizerSteeringOptions& options) {
  if (auto e = options.Validate(); !e.empty()) throw Error("eval regularizer: " + e);
  if (!g.regularizer.model) throw Error("eval regularizer: the model has no Logits Regularizer (control.ckpt)");
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard ng;
  auto& tok = g.tokenizer;
  auto& M = g.masked.model;
  auto& reg = g.regularizer.model;
  tok.model->eval();
  M->eval();
  reg->eval();
  const auto& c = M->config();
  const torch::Tensor C0 = tok.model->quantizer->codebook(0);
  const auto clips = model::encode_clips(tok.model, data, vocabulary);
  const data::Split split = data::split_from_name(options.split);
  std::vector<int> pool;
  for (size_t i = 0; i < clips.size(); ++i)
    if (clips[i].split == split) pool.push_back(int(i));
  if (pool.empty()) throw Error("no clips in the " + options.split + " split long enough to encode");
  const auto sampling = g.regularizer.pelvis_only() ? control::ControlSampling::kPelvis : control::ControlSampling::kMixed;
  const int k = model::top_k_count(0.9, c.codes);
  RegularizerSteering out;
  out.options = options;
  out.sampling = g.regularizer.pelvis_only() ? "pelvis" : "mixed";
  out.clips = int(pool.size());
  Progress bar("eval regularizer", int64_t(options.mask_ratios.size()) * options.batches, options.progress);
  for (double ratio : options.mask_ratios) {
    // The same clips, control and noise at every ratio and for every column.
    torch::manual_seed(options.seed);
    std::mt19937_64 rng(options.seed);
    RegularizerSteeringRow row;
    row.mask_ratio = ratio;
    for (int rep = 0; rep < options.batches; ++rep) {
      const model::TokenBatch b = model::sample_token_batch(clips, pool, options.batch, c.max_tokens, rng);
      const torch::Tensor ids = b.codes.index({Slice(), Slice(), 0}).masked_fill(b.pad, c.pad_id());
      const int64_t B = ids.size(0);
      const torch::Tensor input = mask_fraction(ids, b.pad, b.lengths, ratio, c.mask_id());
      const control::RegularizerTargets t = control::regularizer_targets(tok, b, input, C0, sampling, rng);
      const torch::Tensor &goal = t.goal, &mask = t.mask;
      const torch::Tensor signal = model::control_signal(goal, mask, t.current);
      const torch::Tensor entries = mask.unsqueeze(-1).expand_as(goal).to(torch::kFloat);
      const torch::Tensor emb = M->embed(input);
      const torch::Tensor text_c = M->text_feature(b.words, torch::Tensor());
      const torch::Tensor text_u = M->text_feature(b.words, torch::ones({B}, torch::kBool));
      // Every column draws its tokens with the same noise, so equal logits give equal figures.
      auto l1_cm = [&](const torch::Tensor& logits) {
        at::Generator gen = at::detail::createCPUGenerator(options.seed + uint64_t(rep));
        const torch::Tensor drawn = model::sample_tokens(model::top_k_filter(logits, k), 1.0, gen).masked_fill(b.pad, 0);
        const torch::Tensor latent = C0.index({drawn}).masked_fill(b.pad.unsqueeze(-1), 0);
        const torch::Tensor joints = control::decode_joints(tok, latent);
        return 100 * (((joints - goal).abs() * entries).sum() / entries.sum().clamp_min(1)).item<double>() / options.batches;
      };
      // Guidance exactly as generation batches it (model::guided_logits_with), through each forward.
      auto guided = [&](const model::EmbeddedForward& forward) { return model::guided_logits_with(forward, emb, text_c, text_u, b.pad, options.cfg); };
      row.base_cm += l1_cm(M->forward_embedded(emb, text_c, b.pad));
      row.steered_cm += l1_cm(reg->forward_embedded(*M, emb, text_c, b.pad, signal));
      row.guided_base_cm += l1_cm(guided([&](const torch::Tensor& e, const torch::Tensor& t, const torch::Tensor& p) { return M->forward_embedded(e, t, p); }));
      row.guided_inside_cm += l1_cm(guided([&](const torch::Tensor& e, const torch::Tensor& t, const torch::Tensor& p) {
        return reg->forward_embedded(*M, e, t, p, signal.repeat({e.size(0) / B, 1, 1}));
      }));
      row.guided_outside_cm += l1_cm(guided([&](const torch::Tensor& e, const torch::Tensor& t, const torch::Tensor& p) {
        return reg->forward_outside_guidance(*M, e, t, p, signal);
      }));
      bar.advance();
    }
    out.rows.push_back(row);
  }
  bar.finish();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

nlohmann::json RegularizerSteering::to_json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : rows)
    rs.push_back({{"mask_ratio", r.mask_ratio}, {"base_l1_cm", r.base_cm}, {"steered_l1_cm", r.steered_cm},
                  {"guided_base_l1_cm", r.guided_base_cm}, {"guided_inside_l1_cm", r.guided_inside_cm},
                  {"guided_outside_l1_cm", r.guided_outside_cm}});
  return {{"split", options.split}, {"cfg", options.cfg}, {"sampling", sampling}, {"clips", clips},
          {"batches", options.batches}, {"batch", options.batch}, {"seed", options.seed}, {"rows", rs}, {"seconds", seconds}};
}

std::string RegularizerSteering::to_markdown(const std::string& command, const std::string& machine) const {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << "# How far the Logits Regularizer steers one pass (" << options.split << " split)\n\n"
    << "Command: `" << command << "`\n\nMachine: " << machine << "\n\n"
    << "This project's model and data, not HumanML3D numbers. " << options.batches << " batches of " << options.batch << " of the "
    << clips << " " << options.split << " clips; each clip's layer-0 codes with the given fraction masked, " << sampling
    << " control drawn as training draws it, the targets the joints the clip's own codes decode to. Each cell: the L1 (cm, per "
       "coordinate) at the controlled entries of the motion that tokens sampled from the logits (top-k, temperature 1) "
       "decode to. Guidance at CFG "
    << options.cfg << ": inside = both passes under the signal (METHOD.md 4.2), outside = the base's guided logits plus the "
                      "conditional pass's steering (`--regularizer-guidance outside`).\n\n"
    << "| masked | no guidance: base | steered | guided: base | inside | outside |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& r : rows)
    o << "| " << std::setprecision(0) << 100 * r.mask_ratio << "% | " << std::setprecision(2) << r.base_cm << " | " << r.steered_cm << " | "
      << r.guided_base_cm << " | " << r.guided_inside_cm << " | " << r.guided_outside_cm << " |\n";
  o << "\n" << std::setprecision(1) << seconds << " s.\n";
  return o.str();
}

RegularizerSteering EvalRegularizerJob::Run() const {
  if (auto e = Validate(); !e.empty()) throw Error("eval regularizer: " + e);
  model::Generator g = model::Generator::load(model);
  model::MotionData d = model::MotionData::load(data);
  model::Vocabulary vocab = model::read_vocabulary(data / "vocab.txt");
  if (g.masked.vocab.words() != vocab.words())
    throw Error({(model / "t2m.ckpt").string(), 0, 0, "vocabulary"}, "the masked transformer's vocabulary is not the dataset's");
  return naming_dataset(data, [&] { return measure_regularizer_steering(g, d, vocab, options); });
}

}  // namespace maskctl::evaluation
