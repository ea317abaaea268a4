#include "maskctl/model/tokenizer.hpp"

#include "maskctl/model/checkpoint.hpp"

#include "maskctl/core/error.hpp"
#include "maskctl/model/conv1d.hpp"

namespace maskctl::model {
namespace nn = torch::nn;

nlohmann::json TokenizerConfig::to_json() const {
  return {{"input_dim", input_dim}, {"width", width}, {"code_dim", code_dim}, {"codes", codes}, {"quantizers", quantizers},
          {"dropout", dropout}, {"quantizer_dropout", quantizer_dropout}, {"ema_decay", ema_decay}};
}

TokenizerConfig TokenizerConfig::from_json(const nlohmann::json& j) {
  TokenizerConfig c;
  c.input_dim = j.at("input_dim");
  c.width = j.at("width");
  c.code_dim = j.at("code_dim");
  c.codes = j.at("codes");
  c.quantizers = j.at("quantizers");
  c.dropout = j.at("dropout");
  c.quantizer_dropout = j.at("quantizer_dropout");
  c.ema_decay = j.at("ema_decay");
  return c;
}

static nn::Conv1d conv(int in, int out, int k, int stride = 1, int pad = 0, int dil = 1) {
  return nn::Conv1d(nn::Conv1dOptions(in, out, k).stride(stride).padding(pad).dilation(dil));
}

ResBlockImpl::ResBlockImpl(int w, int d, double p) {
  c1 = register_module("c1", conv(w, w, 3, 1, d, d));
  c2 = register_module("c2", conv(w, w, 1));
  drop = register_module("drop", nn::Dropout(p));
}

torch::Tensor ResBlockImpl::forward(const torch::Tensor& x) {
  // The dilated kernel through conv1d: at batch 1 (control's passes) oneDNN runs it faster.
  return x + drop(c2(torch::relu(conv1d(c1, torch::relu(x)))));
}

Resnet1DImpl::Resnet1DImpl(int w, double p) {
  blocks = register_module("blocks", nn::ModuleList());
  for (int d : {9, 3, 1}) blocks->push_back(ResBlock(w, d, p));
}

torch::Tensor Resnet1DImpl::forward(torch::Tensor x) {
  for (auto& b : *blocks) x = b->as<ResBlock>()->forward(x);
  return x;
}

ResidualVQImpl::ResidualVQImpl(const TokenizerConfig& c) : cfg_(c) {
  codebooks = register_buffer("codebooks", torch::zeros({c.quantizers, c.codes, c.code_dim}));
  ema_count = register_buffer("ema_count", torch::ones({c.quantizers, c.codes}));
  ema_sum = register_buffer("ema_sum", torch::zeros({c.quantizers, c.codes, c.code_dim}));
  initialised = register_buffer("initialised", torch::zeros({c.quantizers}));
}

ResidualVQImpl::Out ResidualVQImpl::forward(const torch::Tensor& z) {
  const int64_t B = z.size(0), D = z.size(1), N = z.size(2);
  torch::Tensor flat = z.permute({0, 2, 1}).reshape({B * N, D});
  torch::Tensor residual = flat.detach();
  torch::Tensor total = torch::zeros_like(flat);
  int active = cfg_.quantizers;
  if (is_training() && torch::rand({1}).item<double>() < cfg_.quantizer_dropout)
    active = 1 + int(torch::randint(cfg_.quantizers, {1}).item<int64_t>());
  torch::Tensor codes = torch::full({B * N, cfg_.quantizers}, -1, torch::kLong);
  Out out;
  for (int q = 0; q < active; ++q) {
    torch::Tensor cb = codebooks[q];
    if (is_training() && initialised[q].item<float>() == 0) {
      // Initialise from this batch's residuals (with replacement when the batch is small).
      torch::Tensor pick = torch::randint(B * N, {cfg_.codes}, torch::kLong);
      torch::NoGradGuard g;
      cb.copy_(residual.index_select(0, pick));
      ema_sum[q].copy_(cb);
      ema_count[q].fill_(1.0);
      initialised[q].fill_(1.0);
    }
    torch::Tensor dist = residual.pow(2).sum(1, true) - 2 * residual.matmul(cb.t()) + cb.pow(2).sum(1).unsqueeze(0);
    torch::Tensor idx = dist.argmin(1);
    torch::Tensor chosen = cb.index_select(0, idx);
    if (is_training()) {
      torch::NoGradGuard g;
      torch::Tensor onehot_count = torch::zeros({cfg_.codes}).index_add_(0, idx, torch::ones({B * N}));
      torch::Tensor sums = torch::zeros({cfg_.codes, D}).index_add_(0, idx, residual);
      double d = cfg_.ema_decay;
      ema_count[q].mul_(d).add_(onehot_count, 1 - d);
      ema_sum[q].mul_(d).add_(sums, 1 - d);
      torch::Tensor n = ema_count[q].sum();
      torch::Tensor smoothed = (ema_count[q] + 1e-5) / (n + cfg_.codes * 1e-5) * n;
      cb.copy_(ema_sum[q] / smoothed.unsqueeze(1));
      // Dead codes (EMA count < 1) restart at random residuals of this batch.
      torch::Tensor dead = (ema_count[q] < 1.0).nonzero().squeeze(1);
      if (dead.numel() > 0) {
        torch::Tensor pick = torch::randint(B * N, {dead.size(0)}, torch::kLong);
        torch::Tensor fresh = residual.index_select(0, pick);
        cb.index_copy_(0, dead, fresh);
        ema_sum[q].index_copy_(0, dead, fresh);
        ema_count[q].index_fill_(0, dead, 1.0);
      }
      if (q == 0) {
        torch::Tensor prob = onehot_count / double(B * N);
        out.perplexity0 = torch::exp(-(prob * torch::log(prob + 1e-10)).sum()).item<double>();
      }
    }
    codes.index_put_({torch::indexing::Slice(), q}, idx);
    total = total + chosen;
    residual = residual - chosen;
  }
  torch::Tensor st = flat + (total - flat).detach();
  out.commit = torch::mse_loss(flat, total.detach());
  out.quantized = st.reshape({B, N, D}).permute({0, 2, 1});
  out.codes = codes.reshape({B, N, cfg_.quantizers});
  return out;
}

torch::Tensor ResidualVQImpl::embed(const torch::Tensor& codes) const {
  const int64_t B = codes.size(0), N = codes.size(1), q = codes.size(2);
  torch::Tensor sum = torch::zeros({B * N, cfg_.code_dim});
  torch::Tensor flat = codes.reshape({B * N, q});
  for (int64_t l = 0; l < q; ++l) {
    torch::Tensor c = flat.index({torch::indexing::Slice(), l});
    torch::Tensor valid = (c >= 0).to(torch::kFloat).unsqueeze(1);
    sum = sum + codebooks[l].index_select(0, c.clamp_min(0)) * valid;
  }
  return sum.reshape({B, N, cfg_.code_dim}).permute({0, 2, 1});
}

TokenizerImpl::TokenizerImpl(const TokenizerConfig& c) : cfg_(c) {
  const int W = c.width, D = c.code_dim;
  encoder = register_module("encoder", nn::Sequential(conv(c.input_dim, W, 3, 1, 1), nn::ReLU(),
                                                      conv(W, W, 4, 2, 1), Resnet1D(W, c.dropout),
                                                      conv(W, W, 4, 2, 1), Resnet1D(W, c.dropout),
                                                      conv(W, D, 3, 1, 1)));
  auto up = [] { return nn::Upsample(nn::UpsampleOptions().scale_factor(std::vector<double>{2.0}).mode(torch::kNearest)); };
  decoder = register_module("decoder", nn::Sequential(conv(D, W, 3, 1, 1), nn::ReLU(),
                                                      Resnet1D(W, c.dropout), up(), conv(W, W, 3, 1, 1),
                                                      Resnet1D(W, c.dropout), up(), conv(W, W, 3, 1, 1),
                                                      conv(W, W, 3, 1, 1), nn::ReLU(), conv(W, c.input_dim, 3, 1, 1)));
  quantizer = register_module("quantizer", ResidualVQ(c));
}

torch::Tensor TokenizerImpl::encode_latent(const torch::Tensor& x) { return encoder->forward(x.permute({0, 2, 1})); }

torch::Tensor TokenizerImpl::decode_latent(const torch::Tensor& z) { return decoder->forward(z).permute({0, 2, 1}); }

torch::Tensor TokenizerImpl::decode_latent_channels(const torch::Tensor& z, int64_t channels) {
  auto last = decoder->ptr<nn::Conv1dImpl>(decoder->size() - 1);  // the output layer (the constructor's)
  if (channels < 1 || channels > last->options.out_channels())
    throw Error("decode_latent_channels: " + std::to_string(channels) + " channels asked of a decoder with " +
                std::to_string(last->options.out_channels()));
  torch::Tensor h = z;
  for (auto it = decoder->begin(); it + 1 != decoder->end(); ++it) h = it->forward<torch::Tensor>(h);
  const auto& o = last->options;
  auto fo = nn::functional::Conv1dFuncOptions().stride(o.stride()).padding(o.padding()).dilation(o.dilation()).groups(o.groups());
  return nn::functional::conv1d(h, last->weight.narrow(0, 0, channels), fo.bias(last->bias.narrow(0, 0, channels))).permute({0, 2, 1});
}

TokenizerImpl::Out TokenizerImpl::forward(const torch::Tensor& x) {
  auto q = quantizer->forward(encode_latent(x));
  return {decode_latent(q.quantized), q.codes, q.commit, q.perplexity0};
}

torch::Tensor TokenizerImpl::encode(const torch::Tensor& x) { return quantizer->forward(encode_latent(x)).codes; }

torch::Tensor TokenizerImpl::decode(const torch::Tensor& codes) { return decode_latent(quantizer->embed(codes)); }

double TokenizerImpl::code_fingerprint() const {
  torch::NoGradGuard ng;
  double f = parameter_fingerprint(*encoder);
  for (int q = 0; q < quantizer->layers(); ++q) {
    torch::Tensor c = quantizer->codebook(q).detach().to(torch::kDouble);
    f += double(q + 1) * c.sum().item<double>() + c.pow(2).sum().item<double>();
  }
  return f;
}

}  // namespace maskctl::model
