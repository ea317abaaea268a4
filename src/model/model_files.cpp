#include "maskctl/model/model_files.hpp"

#include <sstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/model/checkpoint.hpp"
#include "maskctl/model/evaluator.hpp"

namespace maskctl::model {

static nlohmann::json config_of(const std::filesystem::path& p, const nlohmann::json& meta) {
  if (!meta.contains("config") || !meta["config"].is_object())
    throw Error({p.string(), 0, 0, "config"}, "checkpoint metadata has no model configuration");
  return meta["config"];
}

template <class F>
static auto guarded(const std::filesystem::path& p, F f) {
  try {
    return f();
  } catch (const nlohmann::json::exception& e) {
    throw Error({p.string(), 0, 0, "config"}, std::string("checkpoint configuration is incomplete: ") + e.what());
  }
}

LoadedTokenizer load_tokenizer(const std::filesystem::path& p) {
  nlohmann::json meta = read_checkpoint_meta(p);
  return guarded(p, [&] {
    LoadedTokenizer t;
    nlohmann::json cfg = config_of(p, meta);
    t.model = Tokenizer(TokenizerConfig::from_json(cfg));
    t.meta = load_checkpoint(p, "tokenizer", cfg, *t.model).meta;
    t.norm = Normaliser::from_vectors(t.meta.at("mean").get<std::vector<float>>(), t.meta.at("std").get<std::vector<float>>());
    t.model->eval();
    return t;
  });
}

LoadedMaskTransformer load_mask_transformer(const std::filesystem::path& p) {
  nlohmann::json meta = read_checkpoint_meta(p);
  return guarded(p, [&] {
    LoadedMaskTransformer t;
    nlohmann::json cfg = config_of(p, meta);
    t.model = MaskTransformer(TransformerConfig::from_json(cfg));
    t.meta = load_checkpoint(p, "t2m", cfg, *t.model).meta;
    t.vocab = Vocabulary(t.meta.at("vocabulary").get<std::vector<std::string>>());
    t.model->eval();
    return t;
  });
}

LoadedResidualTransformer load_residual_transformer(const std::filesystem::path& p) {
  nlohmann::json meta = read_checkpoint_meta(p);
  return guarded(p, [&] {
    LoadedResidualTransformer t;
    nlohmann::json cfg = config_of(p, meta);
    t.model = ResidualTransformer(TransformerConfig::from_json(cfg));
    t.meta = load_checkpoint(p, "residual", cfg, *t.model).meta;
    t.model->eval();
    return t;
  });
}

LoadedEvaluator load_evaluator(const std::filesystem::path& p) {
  nlohmann::json meta = read_checkpoint_meta(p);
  return guarded(p, [&] {
    LoadedEvaluator t;
    nlohmann::json cfg = config_of(p, meta);
    t.model = TextMotionEvaluator(EvaluatorConfig::from_json(cfg));
    t.meta = load_checkpoint(p, "evaluator", cfg, *t.model).meta;
    t.vocab = Vocabulary(t.meta.at("vocabulary").get<std::vector<std::string>>());
    if (t.vocab.size() != t.model->config().vocab)
      throw Error({p.string(), 0, 0, "vocabulary"}, "the vocabulary has " + std::to_string(t.vocab.size()) + " ids but the model " +
                                                       std::to_string(t.model->config().vocab));
    t.norm = Normaliser::from_vectors(t.meta.at("mean").get<std::vector<float>>(), t.meta.at("std").get<std::vector<float>>());
    t.model->eval();
    return t;
  });
}

Vocabulary read_vocabulary(const std::filesystem::path& p) {
  std::istringstream in(read_text_file(p));
  std::vector<std::string> words;
  std::string w;
  while (std::getline(in, w))
    if (!w.empty()) words.push_back(w);
  return Vocabulary(words);
}

}  // namespace maskctl::model
