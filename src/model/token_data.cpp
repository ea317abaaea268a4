#include "maskctl/model/limits.hpp"
#include "maskctl/model/token_data.hpp"

#include "maskctl/core/error.hpp"

namespace maskctl::model {

std::vector<TokenClip> encode_clips(Tokenizer& tok, const MotionData& d, const Vocabulary& vocab) {
  torch::NoGradGuard ng;
  tok->eval();
  std::vector<TokenClip> out;
  for (const auto& c : d.clips) {
    int rows = c.rows() / kFramesPerToken * kFramesPerToken;
    if (rows < 4) continue;
    TokenClip t;
    t.codes = tok->encode(c.features.narrow(0, 0, rows).unsqueeze(0)).squeeze(0).contiguous();
    for (const auto& s : c.captions) t.captions.push_back(vocab.encode(s));
    t.split = c.split;
    out.push_back(std::move(t));
  }
  return out;
}

torch::Tensor pad_words(const std::vector<std::vector<int64_t>>& ids) {
  size_t L = 1;
  for (const auto& v : ids) L = std::max(L, v.size());
  torch::Tensor w = torch::zeros({int64_t(ids.size()), int64_t(L)}, torch::kLong);
  auto a = w.accessor<int64_t, 2>();
  for (size_t b = 0; b < ids.size(); ++b)
    for (size_t i = 0; i < ids[b].size(); ++i) a[int64_t(b)][int64_t(i)] = ids[b][i];
  return w;
}

TokenBatch sample_token_batch(const std::vector<TokenClip>& clips, const std::vector<int>& pool, int batch, int max_tokens,
                              std::mt19937_64& rng) {
  if (pool.empty()) throw Error("token batch: no clips to sample from");
  const int64_t Q = clips[size_t(pool[0])].codes.size(1);
  TokenBatch b;
  b.codes = torch::zeros({batch, max_tokens, Q}, torch::kLong);
  b.pad = torch::ones({batch, max_tokens}, torch::kBool);
  b.lengths = torch::zeros({batch}, torch::kLong);
  std::vector<std::vector<int64_t>> words;
  std::uniform_int_distribution<size_t> pick(0, pool.size() - 1);
  for (int i = 0; i < batch; ++i) {
    const auto& c = clips[size_t(pool[pick(rng)])];
    int64_t n = c.codes.size(0), m = std::min<int64_t>(n, max_tokens);
    int64_t start = std::uniform_int_distribution<int64_t>(0, n - m)(rng);
    b.codes[i].narrow(0, 0, m).copy_(c.codes.narrow(0, start, m));
    b.pad[i].narrow(0, 0, m).fill_(false);
    b.lengths[i] = m;
    words.push_back(c.captions[std::uniform_int_distribution<size_t>(0, c.captions.size() - 1)(rng)]);
  }
  b.words = pad_words(words);
  return b;
}

}  // namespace maskctl::model
