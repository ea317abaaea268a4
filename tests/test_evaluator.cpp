// The text-motion evaluator at tiny sizes: the contrastive loss against a hand computation,
// embeddings that do not depend on a batch's padding, training that separates two captioned
// motion classes, and its checkpoint's round trip and errors.
#include <gtest/gtest.h>

#include <numeric>

#include "maskctl/core/error.hpp"
#include "maskctl/eval/text_motion_metrics.hpp"
#include "maskctl/model/checkpoint.hpp"
#include "maskctl/model/evaluator.hpp"
#include "maskctl/model/train_evaluator.hpp"
#include "test_util.hpp"

using namespace maskctl;
using namespace maskctl::model;

namespace {

EvaluatorConfig tiny_evaluator(int vocab) {
  EvaluatorConfig c;
  c.hidden = 16;
  c.embed = 8;
  c.word_dim = 8;
  c.vocab = vocab;
  c.max_rows = 48;
  return c;
}

// Two motion classes a caption can tell apart: slow and fast sinusoids in every channel.
MotionData two_class_data() {
  MotionData d;
  d.norm = Normaliser::from_vectors(std::vector<float>(263, 0.f), std::vector<float>(263, 1.f));
  torch::manual_seed(5);
  for (int i = 0; i < 16; ++i) {
    MotionClip c;
    c.name = "clip" + std::to_string(i);
    c.split = data::Split::kTrain;
    const bool fast = i % 2;
    c.captions = {fast ? "a person runs" : "a person walks"};
    const int64_t T = 40 + 4 * (i % 3);
    torch::Tensor t = torch::arange(T).to(torch::kFloat).view({T, 1}) * (fast ? 0.9 : 0.1);
    c.features = torch::sin(t + torch::rand({1, 263}) * 6.28) + 0.05 * torch::randn({T, 263});
    c.joints = torch::zeros({T + 1, 22, 3});
    d.clips.push_back(std::move(c));
  }
  return d;
}

}  // namespace

TEST(ContrastiveLoss, MatchesAHandComputation) {
  torch::Tensor t = torch::tensor({{0.f, 0.f}}), m = torch::tensor({{3.f, 4.f}}), neg = torch::tensor({{1.f, 0.f}});
  // matched: 3^2 + 4^2 = 25; mismatched at distance 1, margin 10: (10 - 1)^2 = 81.
  EXPECT_NEAR(contrastive_loss(t, m, neg, torch::tensor({false}), 10).item<double>(), 106.0, 1e-4);
  // A "negative" with the same caption is not a mismatch: only the matched term is left.
  EXPECT_NEAR(contrastive_loss(t, m, neg, torch::tensor({true}), 10).item<double>(), 25.0, 1e-4);
  // Beyond the margin a negative costs nothing.
  EXPECT_NEAR(contrastive_loss(t, m, torch::tensor({{20.f, 0.f}}), torch::tensor({false}), 10).item<double>(), 25.0, 1e-4);
}

TEST(EvaluatorEncoders, EmbeddingDoesNotDependOnTheBatchPadding) {
  torch::manual_seed(2);
  TextMotionEvaluator ev(tiny_evaluator(10));
  ev->eval();
  torch::NoGradGuard ng;
  torch::Tensor a = torch::randn({24, 259}), b = torch::randn({48, 259});
  auto [x1, r1] = pad_motion_batch({a});
  auto [x2, r2] = pad_motion_batch({a, b});
  EXPECT_EQ(x2.size(1), 48);
  torch::Tensor alone = ev->motion->forward(x1, r1)[0], batched = ev->motion->forward(x2, r2)[0];
  EXPECT_LT((alone - batched).abs().max().item<double>(), 1e-5);
  torch::Tensor c1 = pad_caption_batch({{2, 3}}), c2 = pad_caption_batch({{2, 3}, {4, 5, 6, 7, 8}});
  EXPECT_LT((ev->text->forward(c1)[0] - ev->text->forward(c2)[0]).abs().max().item<double>(), 1e-5);
  // Different captions do give different embeddings.
  EXPECT_GT((ev->text->forward(c2)[0] - ev->text->forward(c2)[1]).abs().max().item<double>(), 1e-4);
}

TEST(EvaluatorTraining, LossFallsAndCaptionsFindTheirMotionClass) {
  MotionData d = two_class_data();
  Vocabulary vocab({"a", "person", "runs", "walks"});
  torch::manual_seed(1);
  TextMotionEvaluator ev(tiny_evaluator(vocab.size()));
  torch::optim::Adam adam(ev->parameters(), torch::optim::AdamOptions(3e-3));
  std::vector<int> pool(d.clips.size());
  std::iota(pool.begin(), pool.end(), 0);
  std::mt19937_64 rng(3);
  auto loss_of = [&](const EvaluatorBatch& b) {
    torch::Tensor t = ev->text->forward(b.words), m = ev->motion->forward(b.motion, b.rows);
    torch::Tensor same = torch::zeros({int64_t(b.captions.size())}, torch::kBool);
    for (size_t i = 0; i < b.captions.size(); ++i) same[int64_t(i)] = b.captions[i] == b.captions[(i + b.captions.size() - 1) % b.captions.size()];
    return contrastive_loss(t, m, m.roll(1, 0), same, 10);
  };
  double first = 0, last = 0;
  for (int step = 0; step < 150; ++step) {
    auto b = sample_evaluator_batch(d, vocab, pool, 16, 48, rng);
    torch::Tensor loss = loss_of(b);
    if (step == 0) first = loss.item<double>();
    last = loss.item<double>();
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  EXPECT_LT(last, 0.3 * first);
  // After training, a caption is nearer to a motion of its own class than to one of the other.
  ev->eval();
  torch::NoGradGuard ng;
  auto b = sample_evaluator_batch(d, vocab, pool, 32, 48, rng);
  torch::Tensor t = ev->text->forward(b.words), m = ev->motion->forward(b.motion, b.rows);
  int right = 0, total = 0;
  for (int64_t i = 0; i < 32; ++i)
    for (int64_t j = 0; j < 32; ++j) {
      if (b.captions[size_t(i)] == b.captions[size_t(j)]) continue;
      // text i vs its own motion i and a motion j of the other class
      right += (t[i] - m[i]).norm().item<double>() < (t[i] - m[j]).norm().item<double>();
      ++total;
    }
  EXPECT_GT(double(right) / total, 0.9);
}

TEST(EvaluatorCheckpoint, RoundTripAndMismatchesAreErrors) {
  auto dir = test::temp_dir("evaluator_ckpt");
  Vocabulary vocab({"a", "person", "runs"});
  auto cfg = tiny_evaluator(vocab.size());
  torch::manual_seed(4);
  TextMotionEvaluator ev(cfg);
  nlohmann::json meta = {{"config", cfg.to_json()}, {"vocabulary", vocab.words()},
                         {"mean", std::vector<float>(263, 0.f)}, {"std", std::vector<float>(263, 1.f)}};
  save_checkpoint(dir / "e.ckpt", "evaluator", meta, *ev);
  LoadedEvaluator l = load_evaluator(dir / "e.ckpt");
  ev->eval();
  {
    torch::NoGradGuard ng;
    torch::Tensor ids = pad_caption_batch({vocab.encode("a person runs")});
    EXPECT_TRUE(torch::equal(ev->text->forward(ids), l.model->text->forward(ids)));
  }
  auto walk = JointPositions::zeros(30, 22);
  for (int f = 0; f < 30; ++f)
    for (int j = 0; j < 22; ++j) walk.at(f, j)[1] = 0.05f * float(j), walk.at(f, j)[2] = 0.03f * float(f);
  EXPECT_EQ(l.embed_motions({walk}).at(0).size(), size_t(cfg.embed));
  EXPECT_EQ(l.embed_captions({"a person runs", "an unknown word"}).size(), size_t(2));
  // Another model kind under the same name, and a vocabulary that does not fit the model.
  save_checkpoint(dir / "k.ckpt", "t2m", meta, *ev);
  EXPECT_THROW(load_evaluator(dir / "k.ckpt"), Error);
  nlohmann::json bad = meta;
  bad["vocabulary"] = std::vector<std::string>{"a"};
  save_checkpoint(dir / "v.ckpt", "evaluator", bad, *ev);
  try {
    load_evaluator(dir / "v.ckpt");
    FAIL() << "a vocabulary of the wrong size loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vocabulary"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
