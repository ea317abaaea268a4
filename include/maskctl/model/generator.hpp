#pragma once
// Text -> motion with the trained core: MaskGIT unmasking of layer-0 codes with CFG,
// temperature and top-k (METHOD.md 3.2, the loop in model/maskgit.hpp), one pass per residual
// layer, decoding, R. Batched over prompts; the same seed gives bit-identical joints on the same
// machine.
#include <filesystem>
#include <vector>

#include "maskctl/model/generate_options.hpp"
#include "maskctl/model/limits.hpp"
#include "maskctl/model/maskgit.hpp"
#include "maskctl/model/model_files.hpp"

namespace maskctl::model {

class Generator {
 public:
  // Reads DIR/tokenizer.ckpt, DIR/t2m.ckpt, DIR/residual.ckpt, and DIR/control.ckpt (the Logits
  // Regularizer, METHOD.md 4) where the folder has it.
  static Generator load(const std::filesystem::path& dir);
  std::vector<GeneratedMotion> generate(const std::vector<GenerateRequest>& reqs, const GenerateOptions& opt);
  // The longest motion this model makes, in frames (its token limit x kFramesPerToken).
  int max_frames() const { return kFramesPerToken * masked.model->config().max_tokens; }
  // "" when `frames` is a length this model can make (kMinFrames..max_frames()), else why not.
  std::string check_frames(int frames) const;

  LoadedTokenizer tokenizer;
  LoadedMaskTransformer masked;
  LoadedResidualTransformer residual;
  LoadedRegularizer regularizer;  // model null where the folder has none
};

}  // namespace maskctl::model
