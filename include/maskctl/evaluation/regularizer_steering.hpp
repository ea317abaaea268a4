#pragma once
// How far a trained Logits Regularizer steers one pass of the masked transformer (`maskctl eval
// regularizer`), and how much of it survives classifier-free guidance. Clips of a split, their
// layer-0 codes with a fixed fraction masked (the rest kept, as at an unmasking step), control
// drawn as training draws it (control/train_regularizer.hpp) with the joints the clip's own codes
// decode to as targets. Per mask ratio: the L1 (cm) at the controlled entries of the motion that
// tokens sampled from the logits decode to (top-k and temperature 1, as generation draws them),
// without control and with it, for the conditional pass alone and under guidance with the signal
// inside both passes (METHOD.md 4.2) or outside guidance (control::RegularizerGuidance).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "maskctl/model/generator.hpp"
#include "maskctl/model/motion_data.hpp"

namespace maskctl::evaluation {

struct RegularizerSteeringOptions {
  std::string split = "val";
  std::vector<double> mask_ratios{1.0, 0.9, 0.7, 0.5, 0.3, 0.0};
  double cfg = model::kCfgUnderGoals;
  int batches = 4;  // of `batch` clips, drawn as training draws them
  int batch = 64;
  uint64_t seed = 12345;
  bool progress = true;
  std::string Validate() const;
};

struct RegularizerSteeringRow {
  double mask_ratio = 0;
  double base_cm = 0, steered_cm = 0;                           // the conditional pass alone
  double guided_base_cm = 0, guided_inside_cm = 0, guided_outside_cm = 0;  // guidance at options.cfg
};

struct RegularizerSteering {
  RegularizerSteeringOptions options;
  std::string sampling;  // the control the checkpoint was trained on: pelvis or mixed
  int clips = 0;         // in the split's pool
  std::vector<RegularizerSteeringRow> rows;
  double seconds = 0;
  nlohmann::json to_json() const;
  std::string to_markdown(const std::string& command, const std::string& machine) const;
};

// `g` must hold a regularizer; `vocabulary` is the dataset's (the masked transformer's own).
RegularizerSteering measure_regularizer_steering(model::Generator& g, const model::MotionData& data, const model::Vocabulary& vocabulary,
                                                 const RegularizerSteeringOptions& options);

struct EvalRegularizerJob {
  std::filesystem::path model;  // folder with tokenizer.ckpt, t2m.ckpt, residual.ckpt, control.ckpt
  std::filesystem::path data;   // built dataset folder
  RegularizerSteeringOptions options;
  std::string Validate() const;
  RegularizerSteering Run() const;
};

}  // namespace maskctl::evaluation
