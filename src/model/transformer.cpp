#include "maskctl/model/transformer.hpp"

#include <cmath>

namespace maskctl::model {
namespace nn = torch::nn;
using torch::indexing::Slice;

nlohmann::json TransformerConfig::to_json() const {
  return {{"codes", codes}, {"quantizers", quantizers}, {"d_model", d_model}, {"heads", heads}, {"layers", layers},
          {"ff", ff}, {"dropout", dropout}, {"max_tokens", max_tokens}, {"vocab", vocab}, {"word_dim", word_dim}};
}

TransformerConfig TransformerConfig::from_json(const nlohmann::json& j) {
  TransformerConfig c;
  c.codes = j.at("codes");
  c.quantizers = j.at("quantizers");
  c.d_model = j.at("d_model");
  c.heads = j.at("heads");
  c.layers = j.at("layers");
  c.ff = j.at("ff");
  c.dropout = j.at("dropout");
  c.max_tokens = j.at("max_tokens");
  c.vocab = j.at("vocab");
  c.word_dim = j.at("word_dim");
  return c;
}

TextEncoderImpl::TextEncoderImpl(const TransformerConfig& c) {
  emb = register_module("emb", nn::Embedding(nn::EmbeddingOptions(c.vocab, c.word_dim).padding_idx(0)));
  gru = register_module("gru", nn::GRU(nn::GRUOptions(c.word_dim, c.word_dim).batch_first(true)));
  out = register_module("out", nn::Linear(2 * c.word_dim, c.d_model));
}

torch::Tensor TextEncoderImpl::forward(const torch::Tensor& ids) {
  // Forward GRU; features = [state at the last real word, mean of outputs over real words].
  torch::Tensor e = emb(ids);
  torch::Tensor h = std::get<0>(gru(e));  // [B, L, w]
  torch::Tensor valid = (ids != 0).to(torch::kFloat).unsqueeze(-1);
  torch::Tensor len = valid.sum(1).clamp_min(1);
  torch::Tensor mean = (h * valid).sum(1) / len;
  torch::Tensor last_idx = (len.squeeze(-1).to(torch::kLong) - 1).view({-1, 1, 1}).expand({-1, 1, h.size(2)});
  torch::Tensor last = h.gather(1, last_idx).squeeze(1);
  return out(torch::cat({last, mean}, -1));
}

EncoderLayerImpl::EncoderLayerImpl(int d, int heads, int ff, double p) : heads_(heads) {
  qkv = register_module("qkv", nn::Linear(d, 3 * d));
  proj = register_module("proj", nn::Linear(d, d));
  ff1 = register_module("ff1", nn::Linear(d, ff));
  ff2 = register_module("ff2", nn::Linear(ff, d));
  ln1 = register_module("ln1", nn::LayerNorm(nn::LayerNormOptions({d})));
  ln2 = register_module("ln2", nn::LayerNorm(nn::LayerNormOptions({d})));
  drop = register_module("drop", nn::Dropout(p));
}

torch::Tensor EncoderLayerImpl::forward(const torch::Tensor& x, const torch::Tensor& pad) {
  const int64_t B = x.size(0), S = x.size(1), D = x.size(2), H = heads_, hd = D / H;
  auto t = qkv(x).view({B, S, 3, H, hd}).permute({2, 0, 3, 1, 4});  // [3, B, H, S, hd]
  torch::Tensor q = t[0], k = t[1], v = t[2];
  torch::Tensor att = q.matmul(k.transpose(-2, -1)) / std::sqrt(double(hd));
  if (pad.defined()) att = att.masked_fill(pad.view({B, 1, 1, S}), -1e9);
  att = torch::softmax(att, -1);
  torch::Tensor y = drop(att).matmul(v).permute({0, 2, 1, 3}).reshape({B, S, D});
  torch::Tensor h = ln1(x + drop(proj(y)));
  return ln2(h + drop(ff2(drop(torch::gelu(ff1(h))))));
}

torch::Tensor sinusoidal_positions(int n, int d) {
  torch::Tensor pos = torch::arange(n, torch::kFloat).unsqueeze(1);
  torch::Tensor div = torch::exp(torch::arange(0, d, 2, torch::kFloat) * (-std::log(10000.0) / d));
  torch::Tensor pe = torch::zeros({n, d});
  pe.index_put_({Slice(), Slice(0, torch::indexing::None, 2)}, torch::sin(pos * div));
  pe.index_put_({Slice(), Slice(1, torch::indexing::None, 2)}, torch::cos(pos * div));
  return pe;
}

static nn::Sequential make_head(int d, int codes) {
  return nn::Sequential(nn::Linear(d, d), nn::GELU(), nn::LayerNorm(nn::LayerNormOptions({d})), nn::Linear(d, codes));
}

static torch::Tensor run_layers(nn::ModuleList& layers, torch::Tensor x, const torch::Tensor& pad) {
  for (auto& l : *layers) x = l->as<EncoderLayer>()->forward(x, pad);
  return x;
}

static torch::Tensor zero_dropped(torch::Tensor t, const torch::Tensor& drop) {
  if (!drop.defined()) return t;
  return t * (1 - drop.to(torch::kFloat)).unsqueeze(1);
}

MaskTransformerImpl::MaskTransformerImpl(const TransformerConfig& c) : cfg_(c) {
  text_encoder = register_module("text_encoder", TextEncoder(c));
  token_emb = register_module("token_emb", nn::Embedding(c.codes + 2, c.d_model));
  text_proj = register_module("text_proj", nn::Linear(c.d_model, c.d_model));
  layers = register_module("layers", nn::ModuleList());
  for (int i = 0; i < c.layers; ++i) layers->push_back(EncoderLayer(c.d_model, c.heads, c.ff, c.dropout));
  head = register_module("head", make_head(c.d_model, c.codes));
  length_head = register_module("length_head", nn::Linear(c.d_model, c.max_tokens + 1));
  positions = register_buffer("positions", sinusoidal_positions(c.max_tokens + 1, c.d_model));
}

torch::Tensor MaskTransformerImpl::text_feature(const torch::Tensor& word_ids, const torch::Tensor& drop) {
  return zero_dropped(text_encoder(word_ids), drop);
}

torch::Tensor MaskTransformerImpl::embed(const torch::Tensor& ids) { return token_emb(ids); }

torch::Tensor MaskTransformerImpl::forward_embedded(const torch::Tensor& emb, const torch::Tensor& text, const torch::Tensor& pad) {
  const int64_t B = emb.size(0), N = emb.size(1);
  torch::Tensor x = torch::cat({text_proj(text).unsqueeze(1), emb}, 1) + positions.narrow(0, 0, N + 1).unsqueeze(0);
  torch::Tensor full_pad = torch::cat({torch::zeros({B, 1}, torch::kBool), pad}, 1);
  torch::Tensor h = run_layers(layers, x, full_pad);
  return head->forward(h.narrow(1, 1, N));
}

ResidualTransformerImpl::ResidualTransformerImpl(const TransformerConfig& c) : cfg_(c) {
  text_encoder = register_module("text_encoder", TextEncoder(c));
  token_tables = register_parameter("token_tables", torch::randn({c.quantizers, c.codes + 1, c.d_model}) * 0.02);
  q_proj = register_module("q_proj", nn::Linear(c.quantizers, c.d_model));
  text_proj = register_module("text_proj", nn::Linear(c.d_model, c.d_model));
  layers = register_module("layers", nn::ModuleList());
  for (int i = 0; i < c.layers; ++i) layers->push_back(EncoderLayer(c.d_model, c.heads, c.ff, c.dropout));
  head = register_module("head", nn::Sequential(nn::Linear(c.d_model, c.d_model), nn::GELU(),
                                                nn::LayerNorm(nn::LayerNormOptions({c.d_model}))));
  positions = register_buffer("positions", sinusoidal_positions(c.max_tokens + 2, c.d_model));
}

torch::Tensor ResidualTransformerImpl::text_feature(const torch::Tensor& word_ids, const torch::Tensor& drop) {
  return zero_dropped(text_encoder(word_ids), drop);
}

torch::Tensor ResidualTransformerImpl::forward(const torch::Tensor& codes, const torch::Tensor& q, const torch::Tensor& text,
                                               const torch::Tensor& pad) {
  const int64_t B = codes.size(0), N = codes.size(1), K = cfg_.codes;
  // History: sum over layers j < q of table_j[code_j]; pad positions use the pad row.
  torch::Tensor hist = torch::zeros({B, N, cfg_.d_model});
  for (int j = 0; j + 1 < cfg_.quantizers; ++j) {
    torch::Tensor c = codes.index({Slice(), Slice(), j}).clamp(0, K).masked_fill(pad, K);
    torch::Tensor e = token_tables[j].index_select(0, c.reshape({-1})).view({B, N, cfg_.d_model});
    torch::Tensor use = (q > j).to(torch::kFloat).view({B, 1, 1});
    hist = hist + e * use;
  }
  torch::Tensor qtok = q_proj(torch::one_hot(q, cfg_.quantizers).to(torch::kFloat));
  torch::Tensor x = torch::cat({text_proj(text).unsqueeze(1), qtok.unsqueeze(1), hist}, 1) +
                    positions.narrow(0, 0, N + 2).unsqueeze(0);
  torch::Tensor full_pad = torch::cat({torch::zeros({B, 2}, torch::kBool), pad}, 1);
  torch::Tensor h = head->forward(run_layers(layers, x, full_pad).narrow(1, 2, N));
  // Output projection shares layer q's token table (rows 0..K-1).
  torch::Tensor table = token_tables.index_select(0, q).narrow(1, 0, K);  // [B, K, d]
  return h.matmul(table.transpose(1, 2));
}

}  // namespace maskctl::model
