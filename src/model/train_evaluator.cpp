#include "maskctl/model/limits.hpp"
#include "maskctl/model/train_evaluator.hpp"

#include <chrono>
#include <iostream>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/eval/text_motion_metrics.hpp"
#include "maskctl/features/humanml3d.hpp"
#include "maskctl/model/model_files.hpp"
#include "maskctl/model/training_loop.hpp"

namespace maskctl::model {

std::string TrainEvaluatorJob::Validate() const {
  std::string e = opt.Validate();
  if (!e.empty()) return e;
  if (opt.batch < 2) return "--batch must be >= 2 (negatives come from the batch)";
  if (!(margin > 0)) return "--margin must be > 0";
  if (cfg.hidden < 1 || cfg.embed < 1 || cfg.word_dim < 1) return "evaluator sizes must be >= 1";
  if (cfg.max_rows < 8 || cfg.max_rows % 4) return "--max-rows must be a multiple of 4, >= 8";
  return "";
}

EvaluatorBatch sample_evaluator_batch(const MotionData& d, const Vocabulary& vocab, const std::vector<int>& pool, int batch,
                                      int max_rows, std::mt19937_64& rng) {
  if (pool.empty()) throw Error("evaluator: no clips to sample from");
  EvaluatorBatch b;
  std::vector<torch::Tensor> x;
  std::vector<std::vector<int64_t>> ids;
  for (int k = 0; k < batch; ++k) {
    const auto& c = d.clips[size_t(pool[rng() % pool.size()])];
    int rows = std::min(c.rows(), max_rows) / kFramesPerToken * kFramesPerToken;
    if (rows > 8 && rng() % 2) rows -= 4;
    int start = int(rng() % uint64_t(c.rows() - rows + 1));
    x.push_back(c.features.narrow(0, start, rows).narrow(1, 0, features::kContactBegin));
    b.captions.push_back(c.captions[rng() % c.captions.size()]);
    ids.push_back(vocab.encode(b.captions.back()));
  }
  std::tie(b.motion, b.rows) = pad_motion_batch(x);
  b.words = pad_caption_batch(ids);
  return b;
}

namespace {

struct Forward {
  torch::Tensor loss, text, motion;
};

Forward evaluator_step(TextMotionEvaluator& m, const EvaluatorBatch& b, double margin, std::mt19937_64& rng) {
  const int64_t B = b.motion.size(0);
  torch::Tensor t = m->text->forward(b.words), mo = m->motion->forward(b.motion, b.rows);
  const int64_t shift = 1 + int64_t(rng() % uint64_t(B - 1));
  torch::Tensor neg = mo.roll(shift, 0);  // neg[i] = mo[i - shift]
  torch::Tensor same = torch::zeros({B}, torch::kBool);
  for (int64_t i = 0; i < B; ++i) same[i] = b.captions[size_t(i)] == b.captions[size_t((i - shift + B) % B)];
  return {contrastive_loss(t, mo, neg, same, margin), t, mo};
}

}  // namespace

TrainingResult TrainEvaluatorJob::Run() {
  if (auto e = Validate(); !e.empty()) throw Error("train evaluator: " + e);
  auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(opt.out);
  MotionData d = MotionData::load(opt.data);
  Vocabulary vocab = read_vocabulary(opt.data / "vocab.txt");
  cfg.vocab = vocab.size();
  auto train = d.indices(data::Split::kTrain, 24), val = d.indices(data::Split::kVal, 24);
  if (train.empty()) throw Error({opt.data.string()}, "no train clips of at least 24 rows");
  if (val.empty()) {
    std::cerr << "evaluator: warning: the val split is empty; validating on train clips\n";
    val = train;
  }
  std::cerr << "evaluator: " << train.size() << " train / " << val.size() << " val clips, vocabulary " << vocab.size() << "\n";
  torch::manual_seed(opt.seed);
  TextMotionEvaluator model(cfg);
  torch::optim::AdamW adam(model->parameters(), torch::optim::AdamWOptions(opt.lr).betas({0.9, 0.99}).weight_decay(1e-5));
  TrainingLoop loop;
  loop.name = "evaluator";
  loop.log_columns = {};
  loop.val_columns = {"val_loss", "val_top1", "val_top3"};
  loop.step = [&](std::mt19937_64& rng) {
    auto b = sample_evaluator_batch(d, vocab, train, opt.batch, cfg.max_rows, rng);
    return StepReport{evaluator_step(model, b, margin, rng).loss, {}, ""};
  };
  loop.validate = [&] {
    // Fixed val batches of 32, so values compare across steps.
    std::mt19937_64 rng(12345);
    double loss = 0, top1 = 0, top3 = 0;
    const int reps = 16;
    for (int k = 0; k < reps; ++k) {
      auto b = sample_evaluator_batch(d, vocab, val, 32, cfg.max_rows, rng);
      auto f = evaluator_step(model, b, margin, rng);
      loss += f.loss.item<double>() / reps;
      auto rp = eval::r_precision(embedding_rows(f.text), embedding_rows(f.motion), 3);
      top1 += rp[0] / reps;
      top3 += rp[2] / reps;
    }
    return std::vector<double>{loss, top1, top3};
  };
  loop.meta = [&] {
    return nlohmann::json{{"vocabulary", vocab.words()}, {"margin", margin}, {"mean", d.norm.mean_vector()}, {"std", d.norm.std_vector()}};
  };
  return run_training_loop(opt, cfg.to_json(), *model, adam, loop, t0);
}

}  // namespace maskctl::model
