#include "maskctl/model/model_files.hpp"

#include <algorithm>
#include <cmath>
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

// The shape every loader shares: configuration from the metadata, a module built from it, weights
// checked against it, then the loader's own fields (`finish`); a missing field is an error naming p.
template <class Loaded, class Config, class Finish>
static Loaded load_module(const std::filesystem::path& p, const char* kind, Finish finish) {
  nlohmann::json meta = read_checkpoint_meta(p);
  // The kind first: a t2m checkpoint given as the tokenizer lacks the tokenizer's fields, and
  // "configuration is incomplete: key 'input_dim' not found" would not say that.
  require_checkpoint_kind(p.string(), meta, kind);
  return guarded(p, [&] {
    Loaded t;
    nlohmann::json cfg = config_of(p, meta);
    t.model = decltype(t.model)(Config::from_json(cfg));
    t.meta = load_checkpoint(p, kind, cfg, *t.model).meta;
    finish(t);
    t.model->eval();
    return t;
  });
}

static Normaliser normaliser_of(const nlohmann::json& meta) {
  return Normaliser::from_vectors(meta.at("mean").get<std::vector<float>>(), meta.at("std").get<std::vector<float>>());
}

static Vocabulary vocabulary_of(const std::filesystem::path& p, const nlohmann::json& meta, int model_vocab) {
  Vocabulary v(meta.at("vocabulary").get<std::vector<std::string>>());
  if (v.size() != model_vocab)
    throw Error({p.string(), 0, 0, "vocabulary"},
                "the vocabulary has " + std::to_string(v.size()) + " ids but the model " + std::to_string(model_vocab));
  return v;
}

LoadedTokenizer load_tokenizer(const std::filesystem::path& p) {
  return load_module<LoadedTokenizer, TokenizerConfig>(p, "tokenizer", [](LoadedTokenizer& t) { t.norm = normaliser_of(t.meta); });
}

LoadedMaskTransformer load_mask_transformer(const std::filesystem::path& p) {
  return load_module<LoadedMaskTransformer, TransformerConfig>(
      p, "t2m", [&](LoadedMaskTransformer& t) { t.vocab = vocabulary_of(p, t.meta, t.model->config().vocab); });
}

LoadedResidualTransformer load_residual_transformer(const std::filesystem::path& p) {
  return load_module<LoadedResidualTransformer, TransformerConfig>(p, "residual", [](LoadedResidualTransformer&) {});
}

LoadedEvaluator load_evaluator(const std::filesystem::path& p) {
  return load_module<LoadedEvaluator, EvaluatorConfig>(p, "evaluator", [&](LoadedEvaluator& t) {
    t.vocab = vocabulary_of(p, t.meta, t.model->config().vocab);
    t.norm = normaliser_of(t.meta);
  });
}

LoadedRegularizer load_regularizer(const std::filesystem::path& p) {
  return load_module<LoadedRegularizer, RegularizerConfig>(p, "control", [](LoadedRegularizer&) {});
}

void check_regularizer_base(const LoadedRegularizer& reg, MaskTransformerImpl& base, const std::filesystem::path& p) {
  nlohmann::json want = reg.model->config().base.to_json(), have = base.config().to_json();
  want.erase("dropout"), have.erase("dropout");  // dropout is no shape
  if (want != have) throw Error({p.string(), 0, 0, "config.base"}, "the regularizer was built for a masked transformer of another shape than t2m.ckpt's");
  if (!reg.meta.contains("base_fingerprint") || !reg.meta["base_fingerprint"].is_number())
    throw Error({p.string(), 0, 0, "base_fingerprint"}, "the checkpoint does not say which masked transformer it was trained over");
  if (!fingerprints_match(reg.meta["base_fingerprint"].get<double>(), parameter_fingerprint(base)))
    throw Error({p.string(), 0, 0, "base_fingerprint"}, "the regularizer was trained over another masked transformer than t2m.ckpt (retrain it with train control --t2m)");
}

void check_transformer_codes(const nlohmann::json& meta, const TransformerConfig& c, const TokenizerImpl& tokenizer,
                             const std::filesystem::path& p) {
  const TokenizerConfig& t = tokenizer.config();
  if (c.codes != t.codes || c.quantizers != t.quantizers)
    throw Error({p.string(), 0, 0, c.codes != t.codes ? "config.codes" : "config.quantizers"},
                "trained for a tokenizer of " + std::to_string(c.codes) + " codes x " + std::to_string(c.quantizers) +
                    " quantizers, this folder's has " + std::to_string(t.codes) + " x " + std::to_string(t.quantizers));
  if (!meta.is_object() || !meta.contains("code_fingerprint")) return;
  if (!meta["code_fingerprint"].is_number()) throw Error({p.string(), 0, 0, "code_fingerprint"}, "a number expected");
  if (!fingerprints_match(meta["code_fingerprint"].get<double>(), tokenizer.code_fingerprint()))
    throw Error({p.string(), 0, 0, "code_fingerprint"}, "trained on the codes of another tokenizer than this folder's tokenizer.ckpt (" +
                                                            meta.value("tokenizer", std::string("unnamed")) + "); its tokens would decode to garbage");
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
