#include "tiny_model.hpp"

#include "maskctl/data/build_dataset.hpp"
#include "test_util.hpp"

namespace maskctl::test {
using namespace maskctl::model;

TokenizerConfig tiny_tokenizer() {
  TokenizerConfig c;
  c.width = 16;
  c.code_dim = 8;
  c.codes = 16;
  c.quantizers = 3;
  c.dropout = 0.0;
  return c;
}

TransformerConfig tiny_transformer(int vocab) {
  TransformerConfig c;
  c.codes = 16;
  c.quantizers = 3;
  c.d_model = 32;
  c.heads = 2;
  c.layers = 1;
  c.ff = 64;
  c.dropout = 0.0;
  c.max_tokens = 12;
  c.vocab = vocab;
  c.word_dim = 16;
  return c;
}


torch::Tensor smooth_features(int64_t B, int64_t T) {
  torch::manual_seed(3);
  torch::Tensor t = torch::linspace(0, 6.28, T).view({1, T, 1});
  torch::Tensor f = torch::rand({B, 1, 263}) * 3 + 0.5, ph = torch::rand({B, 1, 263}) * 6.28;
  return torch::sin(t * f + ph);
}

Generator tiny_generator() {
  torch::manual_seed(11);
  Generator g;
  g.tokenizer.model = Tokenizer(tiny_tokenizer());
  g.tokenizer.model->forward(smooth_features(4, 32));  // fills the EMA codebooks (zero until the first training pass)
  g.tokenizer.norm = Normaliser::from_vectors(std::vector<float>(263, 0.f), std::vector<float>(263, 0.1f));
  g.masked.vocab = Vocabulary({"a", "person", "walks", "forward", "runs"});
  auto tc = tiny_transformer(g.masked.vocab.size());
  g.masked.model = MaskTransformer(tc);
  g.residual.model = ResidualTransformer(tc);
  g.tokenizer.model->eval();
  g.masked.model->eval();
  g.residual.model->eval();
  return g;
}

LoadedEvaluator tiny_evaluator() {
  torch::manual_seed(2);
  EvaluatorConfig ec;
  ec.hidden = 16;
  ec.embed = 8;
  ec.word_dim = 8;
  LoadedEvaluator ev;
  ev.vocab = Vocabulary({"a", "person", "walks", "forward", "runs"});
  ec.vocab = ev.vocab.size();
  ev.model = TextMotionEvaluator(ec);
  ev.model->eval();
  ev.norm = Normaliser::from_vectors(std::vector<float>(263, 0.f), std::vector<float>(263, 1.f));
  return ev;
}

LogitsRegularizer tiny_regularizer(Generator& g) {
  RegularizerConfig c;
  c.base = g.masked.model->config();
  LogitsRegularizer r(c);
  r->init_from(*g.masked.model);
  r->eval();
  return r;
}

std::filesystem::path build_sample_dataset(const std::filesystem::path& dir) {
  data::BuildOptions o;
  o.source = "bvh:" + sample_dir().string();
  o.out = dir / "built";
  o.phrases = std::filesystem::path(MASKCTL_SOURCE_DIR) / "data/captions/bandai_namco.yaml";
  o.progress = false;
  data::build_dataset(o);
  return o.out;
}

TrainTokenizerJob tiny_tokenizer_job(const std::filesystem::path& data, const std::filesystem::path& out, int iterations) {
  TrainTokenizerJob j;
  j.opt.data = data;
  j.opt.out = out;
  j.opt.iterations = iterations;
  j.opt.batch = 4;
  j.opt.progress = false;
  j.cfg = tiny_tokenizer();
  j.window = 16;
  return j;
}

}  // namespace maskctl::test
