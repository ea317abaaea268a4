#include "maskctl/model/evaluator.hpp"

#include "maskctl/core/error.hpp"
#include "maskctl/features/humanml3d.hpp"

namespace maskctl::model {
namespace nn = torch::nn;

nlohmann::json EvaluatorConfig::to_json() const {
  return {{"input_dim", input_dim}, {"hidden", hidden}, {"embed", embed}, {"word_dim", word_dim}, {"vocab", vocab}, {"max_rows", max_rows}};
}

EvaluatorConfig EvaluatorConfig::from_json(const nlohmann::json& j) {
  EvaluatorConfig c;
  c.input_dim = j.at("input_dim").get<int>();
  c.hidden = j.at("hidden").get<int>();
  c.embed = j.at("embed").get<int>();
  c.word_dim = j.at("word_dim").get<int>();
  c.vocab = j.at("vocab").get<int>();
  c.max_rows = j.at("max_rows").get<int>();
  if (c.input_dim != 259 || c.hidden < 1 || c.hidden > 4096 || c.embed < 1 || c.embed > 4096 || c.word_dim < 1 || c.word_dim > 4096 ||
      c.vocab < 2 || c.vocab > 1000000 || c.max_rows < 4)
    throw Error("evaluator configuration out of range: " + j.dump());
  return c;
}

static nn::Sequential projection(int in, int hidden, int embed) {
  return nn::Sequential(nn::Linear(in, hidden), nn::LayerNorm(nn::LayerNormOptions({hidden})),
                        nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.2)), nn::Linear(hidden, embed));
}

// Final states of both directions of a GRU run over the first `lengths` steps of x [B, T, C].
static torch::Tensor bidirectional_state(nn::GRU& gru, const torch::Tensor& x, const torch::Tensor& lengths) {
  auto packed = nn::utils::rnn::pack_padded_sequence(x, lengths, /*batch_first=*/true, /*enforce_sorted=*/false);
  torch::Tensor h = std::get<1>(gru->forward_with_packed_input(packed));  // [2, B, H]
  return torch::cat({h[0], h[1]}, -1);
}

MotionEncoderImpl::MotionEncoderImpl(const EvaluatorConfig& c) {
  conv1 = register_module("conv1", nn::Conv1d(nn::Conv1dOptions(c.input_dim, c.hidden, 4).stride(2).padding(1)));
  conv2 = register_module("conv2", nn::Conv1d(nn::Conv1dOptions(c.hidden, c.hidden, 4).stride(2).padding(1)));
  drop = register_module("drop", nn::Dropout(0.2));
  gru = register_module("gru", nn::GRU(nn::GRUOptions(c.hidden, c.hidden).batch_first(true).bidirectional(true)));
  out = register_module("out", projection(2 * c.hidden, c.hidden, c.embed));
}

torch::Tensor MotionEncoderImpl::forward(const torch::Tensor& x, const torch::Tensor& rows) {
  namespace F = nn::functional;
  torch::Tensor h = drop(F::leaky_relu(conv1(x.transpose(1, 2)), F::LeakyReLUFuncOptions().negative_slope(0.2)));
  // Zero the first conv's outputs past each motion's end: the second conv must see there what a
  // batch of one would (its zero padding), or an embedding would depend on its batch-mates.
  torch::Tensor half = torch::div(rows.to(torch::kLong), 2, "floor");
  h = h * (torch::arange(h.size(2)).view({1, 1, -1}) < half.view({-1, 1, 1})).to(h.dtype());
  h = F::leaky_relu(conv2(h), F::LeakyReLUFuncOptions().negative_slope(0.2)).transpose(1, 2);  // [B, T/4, H]
  torch::Tensor len = torch::div(rows.to(torch::kLong), 4, "floor").clamp(1, h.size(1));
  return out->forward(bidirectional_state(gru, h, len));
}

CaptionEncoderImpl::CaptionEncoderImpl(const EvaluatorConfig& c) {
  emb = register_module("emb", nn::Embedding(nn::EmbeddingOptions(c.vocab, c.word_dim).padding_idx(0)));
  gru = register_module("gru", nn::GRU(nn::GRUOptions(c.word_dim, c.hidden).batch_first(true).bidirectional(true)));
  out = register_module("out", projection(2 * c.hidden, c.hidden, c.embed));
}

torch::Tensor CaptionEncoderImpl::forward(const torch::Tensor& ids) {
  torch::Tensor len = (ids != Vocabulary::kPad).sum(1).clamp_min(1).to(torch::kLong);
  return out->forward(bidirectional_state(gru, emb(ids), len));
}

TextMotionEvaluatorImpl::TextMotionEvaluatorImpl(const EvaluatorConfig& c) : cfg_(c) {
  motion = register_module("motion", MotionEncoder(c));
  text = register_module("text", CaptionEncoder(c));
}

torch::Tensor contrastive_loss(const torch::Tensor& t, const torch::Tensor& m, const torch::Tensor& neg, const torch::Tensor& same,
                               double margin) {
  torch::Tensor pos = (t - m).pow(2).sum(-1).mean();
  // sqrt of (d^2 + eps): the distance's gradient stays finite when a negative coincides.
  torch::Tensor d = ((t - neg).pow(2).sum(-1) + 1e-8).sqrt();
  torch::Tensor w = (~same).to(torch::kFloat);
  torch::Tensor negl = (torch::relu(margin - d).pow(2) * w).sum() / w.sum().clamp_min(1);
  return pos + negl;
}

torch::Tensor evaluator_input(const JointPositions& joints, const Normaliser& norm) {
  if (joints.frames < 5 || joints.joints != 22) throw Error("evaluator: a motion of at least 5 frames of 22 joints expected");
  std::vector<float> f = features::from_joints(features::canonicalize(joints));
  torch::Tensor x = torch::from_blob(f.data(), {joints.frames - 1, features::kDim}, torch::kFloat32).clone();
  return norm.normalise(x).narrow(1, 0, features::kContactBegin).contiguous();
}

std::pair<torch::Tensor, torch::Tensor> pad_motion_batch(const std::vector<torch::Tensor>& inputs) {
  int64_t T = 0;
  for (const auto& x : inputs) T = std::max(T, x.size(0));
  torch::Tensor x = torch::zeros({int64_t(inputs.size()), T, features::kContactBegin});
  torch::Tensor rows = torch::empty({int64_t(inputs.size())}, torch::kLong);
  for (size_t i = 0; i < inputs.size(); ++i) {
    x[int64_t(i)].narrow(0, 0, inputs[i].size(0)).copy_(inputs[i]);
    rows[int64_t(i)] = inputs[i].size(0);
  }
  return {x, rows};
}

torch::Tensor pad_caption_batch(const std::vector<std::vector<int64_t>>& ids) {
  size_t L = 1;
  for (const auto& v : ids) L = std::max(L, v.size());
  torch::Tensor t = torch::full({int64_t(ids.size()), int64_t(L)}, int64_t(Vocabulary::kPad), torch::kLong);
  for (size_t i = 0; i < ids.size(); ++i)
    for (size_t k = 0; k < ids[i].size(); ++k) t[int64_t(i)][int64_t(k)] = ids[i][k];
  return t;
}

std::vector<std::vector<double>> embedding_rows(const torch::Tensor& e) {
  torch::Tensor c = e.detach().to(torch::kDouble).contiguous();
  std::vector<std::vector<double>> out(size_t(c.size(0)));
  for (int64_t i = 0; i < c.size(0); ++i) out[size_t(i)].assign(c[i].data_ptr<double>(), c[i].data_ptr<double>() + c.size(1));
  return out;
}

std::vector<std::vector<double>> LoadedEvaluator::embed_motions(const std::vector<JointPositions>& motions) {
  torch::NoGradGuard ng;
  std::vector<std::vector<double>> out;
  const int max_rows = model->config().max_rows;
  for (size_t b = 0; b < motions.size(); b += 64) {
    std::vector<torch::Tensor> in;
    for (size_t i = b; i < std::min(motions.size(), b + 64); ++i) {
      torch::Tensor x = evaluator_input(motions[i], norm);
      in.push_back(x.narrow(0, 0, std::min<int64_t>(x.size(0), max_rows)));
    }
    auto [x, rows] = pad_motion_batch(in);
    auto e = embedding_rows(model->motion->forward(x, rows));
    out.insert(out.end(), e.begin(), e.end());
  }
  return out;
}

std::vector<std::vector<double>> LoadedEvaluator::embed_captions(const std::vector<std::string>& captions) {
  torch::NoGradGuard ng;
  std::vector<std::vector<double>> out;
  for (size_t b = 0; b < captions.size(); b += 64) {
    std::vector<std::vector<int64_t>> ids;
    for (size_t i = b; i < std::min(captions.size(), b + 64); ++i) ids.push_back(vocab.encode(captions[i]));
    auto e = embedding_rows(model->text->forward(pad_caption_batch(ids)));
    out.insert(out.end(), e.begin(), e.end());
  }
  return out;
}

}  // namespace maskctl::model
