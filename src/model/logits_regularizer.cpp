#include "maskctl/model/logits_regularizer.hpp"

#include "maskctl/core/error.hpp"

namespace maskctl::model {
namespace nn = torch::nn;

nlohmann::json RegularizerConfig::to_json() const { return {{"base", base.to_json()}, {"signal_channels", signal_channels}}; }

RegularizerConfig RegularizerConfig::from_json(const nlohmann::json& j) {
  RegularizerConfig c;
  c.base = TransformerConfig::from_json(j.at("base"));
  c.signal_channels = j.at("signal_channels");
  return c;
}

torch::Tensor control_signal(const torch::Tensor& targets, const torch::Tensor& mask, const torch::Tensor& current) {
  torch::Tensor idx = torch::tensor(std::vector<int64_t>(kControlJoints.begin(), kControlJoints.end()));
  torch::Tensor t = targets.index_select(2, idx), c = current.index_select(2, idx);
  torch::Tensor m = mask.index_select(2, idx).unsqueeze(-1).to(targets.dtype());
  const int64_t B = targets.size(0), F = targets.size(1);
  return torch::cat({((t - c) * m).reshape({B, F, -1}), (t * m).reshape({B, F, -1})}, -1);
}

torch::Tensor partial_code_embedding(const torch::Tensor& ids, const torch::Tensor& known, const torch::Tensor& codebook0,
                                     const torch::Tensor& pad) {
  const int64_t B = ids.size(0), N = ids.size(1), K = codebook0.size(0);
  torch::Tensor e0 = codebook0.index_select(0, ids.clamp(0, K - 1).reshape({-1})).view({B, N, -1});
  return torch::where(known.unsqueeze(-1), e0, codebook0.mean(0).expand_as(e0)).masked_fill(pad.unsqueeze(-1), 0.0);
}

static nn::Linear zero_linear(int d) {
  nn::Linear l(d, d);
  torch::NoGradGuard ng;
  l->weight.zero_();
  l->bias.zero_();
  return l;
}

LogitsRegularizerImpl::LogitsRegularizerImpl(const RegularizerConfig& c) : cfg_(c) {
  const int d = c.base.d_model;
  // The tokenizer encoder's design: a width conv, then two stride-2 convs (frames -> tokens).
  signal_encoder = register_module("signal_encoder",
                                   nn::Sequential(nn::Conv1d(nn::Conv1dOptions(c.signal_channels, d, 3).padding(1)), nn::ReLU(),
                                                  nn::Conv1d(nn::Conv1dOptions(d, d, 4).stride(2).padding(1)), nn::ReLU(),
                                                  nn::Conv1d(nn::Conv1dOptions(d, d, 4).stride(2).padding(1))));
  zero_in = register_module("zero_in", zero_linear(d));
  copy = register_module("copy", nn::ModuleList());
  zero_out = register_module("zero_out", nn::ModuleList());
  for (int i = 0; i < c.base.layers; ++i) {
    copy->push_back(EncoderLayer(d, c.base.heads, c.base.ff, c.base.dropout));
    zero_out->push_back(zero_linear(d));
  }
}

void LogitsRegularizerImpl::init_from(MaskTransformerImpl& base) {
  if (int(base.layers->size()) != cfg_.base.layers || base.config().d_model != cfg_.base.d_model)
    throw Error("logits regularizer: the base has another shape than the one it was built for");
  torch::NoGradGuard ng;
  for (size_t i = 0; i < copy->size(); ++i) {
    auto src = base.layers[i]->named_parameters();
    for (auto& p : copy[i]->named_parameters()) p.value().copy_(src[p.key()]);
  }
}

torch::Tensor LogitsRegularizerImpl::encode_signal(const torch::Tensor& signal, int64_t tokens) {
  const int64_t F = 4 * tokens;
  torch::Tensor s = signal;
  if (s.size(1) > F) s = s.narrow(1, 0, F);
  else if (s.size(1) < F) s = torch::cat({s, torch::zeros({s.size(0), F - s.size(1), s.size(2)}, s.options())}, 1);
  return signal_encoder->forward(s.transpose(1, 2)).transpose(1, 2);  // [B, N, d]
}

torch::Tensor LogitsRegularizerImpl::forward_embedded(MaskTransformerImpl& base, const torch::Tensor& emb, const torch::Tensor& text,
                                                      const torch::Tensor& pad, const torch::Tensor& signal, const torch::Tensor& steered) {
  if (!signal.defined()) return base.forward_embedded(emb, text, pad);
  const int64_t B = emb.size(0), N = emb.size(1);
  // 0 or 1 per sample: adding an exact zero leaves an unsteered sample's sums bit-identical to the
  // base's. Without `steered` every sample is steered and nothing is multiplied.
  const torch::Tensor gate = steered.defined() ? steered.to(emb.dtype()).view({B, 1, 1}) : torch::Tensor();
  auto gated = [&gate](const torch::Tensor& t) { return gate.defined() ? t * gate : t; };
  torch::Tensor x = torch::cat({base.text_proj(text).unsqueeze(1), emb}, 1) + base.positions.narrow(0, 0, N + 1).unsqueeze(0);
  torch::Tensor c = gated(zero_in(encode_signal(signal, N)));
  x = x + torch::cat({torch::zeros({B, 1, x.size(2)}, x.options()), c}, 1);
  torch::Tensor full_pad = torch::cat({torch::zeros({B, 1}, torch::kBool), pad}, 1);
  torch::Tensor h = x, b = x;
  for (size_t i = 0; i < copy->size(); ++i) {
    h = copy[i]->as<EncoderLayer>()->forward(h, full_pad);
    b = base.layers[i]->as<EncoderLayer>()->forward(b, full_pad) + gated(zero_out[i]->as<nn::Linear>()->forward(h));
  }
  return base.head->forward(b.narrow(1, 1, N));
}

torch::Tensor LogitsRegularizerImpl::forward_outside_guidance(MaskTransformerImpl& base, const torch::Tensor& emb, const torch::Tensor& text,
                                                              const torch::Tensor& pad, const torch::Tensor& signal,
                                                              const torch::Tensor& steered) {
  torch::Tensor passes = base.forward_embedded(emb, text, pad);
  if (!signal.defined()) return passes;
  const int64_t B = signal.size(0);
  if (emb.size(0) % B != 0) throw Error("logits regularizer: the passes are not whole copies of the signal's samples");
  const int64_t copies = emb.size(0) / B;
  // The branch runs over every pass, gated off outside the conditional one, so the batch is the
  // base's own and an unsteered row, or a zero-initialised branch, differs from it by exactly 0.
  const torch::Tensor conditional = steered.defined() ? steered : torch::ones({B}, torch::kBool);
  const torch::Tensor rows = torch::cat({conditional, torch::zeros({(copies - 1) * B}, torch::kBool)});
  const torch::Tensor steering =
      forward_embedded(base, emb, text, pad, signal.repeat({copies, 1, 1}), rows).narrow(0, 0, B) - passes.narrow(0, 0, B);
  return passes + steering.repeat({copies, 1, 1});
}

}  // namespace maskctl::model
