#include "maskctl/control/des.hpp"

#include "maskctl/features/recover.hpp"

namespace maskctl::control {

torch::Tensor gumbel_like(const torch::Tensor& like, at::Generator& gen) {
  // u in (0, 1) exclusive of both ends, so both logs stay finite.
  torch::Tensor u = torch::empty(like.sizes(), like.options().requires_grad(false)).uniform_(1e-10, 1.0 - 1e-7, gen);
  return -torch::log(-torch::log(u));
}

torch::Tensor expected_embedding(const torch::Tensor& logits, const torch::Tensor& codebook, double tau, const torch::Tensor& gumbel,
                                 const torch::Tensor& pad) {
  torch::Tensor z = logits / tau;
  if (gumbel.defined()) z = z + gumbel;
  torch::Tensor e = torch::matmul(torch::softmax(z, -1), codebook.to(logits.dtype()));
  if (pad.defined()) e = e.masked_fill(pad.unsqueeze(-1), 0.0);
  return e;
}

torch::Tensor decode_joints(model::LoadedTokenizer& tokenizer, const torch::Tensor& latent) {
  constexpr int64_t C = features::kRecoverChannels;  // only what R reads is decoded
  const torch::Tensor feat = tokenizer.model->decode_latent_channels(latent.transpose(1, 2), C);
  return features::recover_joints(feat * tokenizer.norm.std.narrow(0, 0, C) + tokenizer.norm.mean.narrow(0, 0, C));
}

}  // namespace maskctl::control
