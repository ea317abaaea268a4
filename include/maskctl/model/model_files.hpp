#pragma once
// Loading trained models back from checkpoints: the configuration comes from the checkpoint's
// metadata, the module is built from it, then the parameters are loaded (and checked).
#include <filesystem>

#include "maskctl/model/logits_regularizer.hpp"
#include "maskctl/model/motion_data.hpp"
#include "maskctl/model/tokenizer.hpp"
#include "maskctl/model/transformer.hpp"
#include "maskctl/model/vocabulary.hpp"

namespace maskctl::model {

struct LoadedTokenizer {
  Tokenizer model{nullptr};
  Normaliser norm;
  nlohmann::json meta;
};
LoadedTokenizer load_tokenizer(const std::filesystem::path& ckpt);

struct LoadedMaskTransformer {
  MaskTransformer model{nullptr};
  Vocabulary vocab;
  nlohmann::json meta;
};
LoadedMaskTransformer load_mask_transformer(const std::filesystem::path& ckpt);

struct LoadedResidualTransformer {
  ResidualTransformer model{nullptr};
  nlohmann::json meta;
};
LoadedResidualTransformer load_residual_transformer(const std::filesystem::path& ckpt);

// A transformer (configuration c) trained on one tokenizer's codes loaded beside another: an error
// naming `ckpt`. The code and quantizer counts must match; then meta["code_fingerprint"] (written
// by train t2m and train residual) must be the tokenizer's. Checkpoints from before the field
// existed carry no fingerprint and are judged on the counts alone.
void check_transformer_codes(const nlohmann::json& meta, const TransformerConfig& c, const TokenizerImpl& tokenizer,
                             const std::filesystem::path& ckpt);

// MaskControl's Logits Regularizer (`maskctl train control`): meta["base_fingerprint"] names the
// masked transformer it was trained over (parameter_fingerprint); loading it for another one is
// an error, since its zero-initialised branches learnt that base's features.
struct LoadedRegularizer {
  LogitsRegularizer model{nullptr};
  nlohmann::json meta;
  // Trained on pelvis control alone (`train control --control pelvis`, meta "sampling"): it never
  // saw a signal on another joint, so it is given the pelvis's targets only.
  bool pelvis_only() const { return meta.is_object() && meta.value("sampling", std::string("mixed")) == "pelvis"; }
};
LoadedRegularizer load_regularizer(const std::filesystem::path& ckpt);
// `reg` was trained over `base` (same shape and fingerprint), else an error naming `ckpt`.
void check_regularizer_base(const LoadedRegularizer& reg, MaskTransformerImpl& base, const std::filesystem::path& ckpt);

Vocabulary read_vocabulary(const std::filesystem::path& vocab_txt);

}  // namespace maskctl::model
