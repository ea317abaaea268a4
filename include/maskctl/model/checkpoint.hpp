#pragma once
// Checkpoint container: magic, format version, JSON metadata (model kind and configuration,
// training step, ...), a libtorch archive of the parameters and buffers, and a checksum.
// Loading checks all of them, so a truncated file, a file of another model kind or another
// configuration is an error that says which, never a silently wrong model.
#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace maskctl::model {

struct CheckpointLimits {
  uint64_t max_bytes = uint64_t(2) << 30;  // 2 GiB
};

// Writes atomically (temporary file + rename).
void save_checkpoint(const std::filesystem::path& path, const std::string& kind, const nlohmann::json& meta,
                     const torch::nn::Module& module, const torch::optim::Optimizer* optimizer = nullptr);

struct LoadedCheckpoint {
  nlohmann::json meta;
  bool has_optimizer = false;
};

// Reads meta only (checks magic, version and checksum).
nlohmann::json read_checkpoint_meta(const std::filesystem::path& path, const CheckpointLimits& lim = {});
// Refuses metadata without a model kind, or of another kind than `kind` ("" takes any), naming both.
void require_checkpoint_kind(const std::string& name, const nlohmann::json& meta, const std::string& kind);

// Loads into `module` (whose shapes must match); `expected_config` must equal meta["config"].
LoadedCheckpoint load_checkpoint(const std::filesystem::path& path, const std::string& kind,
                                 const nlohmann::json& expected_config, torch::nn::Module& module,
                                 torch::optim::Optimizer* optimizer = nullptr, const CheckpointLimits& lim = {});

// A number that tells one set of trained weights from another (moments of every parameter, in
// order, in double precision): a checkpoint trained over a frozen model records it, so that
// loading it over other weights is an error rather than a silently worse model.
double parameter_fingerprint(const torch::nn::Module& module);
// Two fingerprints of the same weights: equal up to the summation's rounding.
bool fingerprints_match(double recorded, double computed);

// Parses checkpoint bytes from memory (for the fuzzer and tests).
LoadedCheckpoint parse_checkpoint(const std::string& bytes, const std::string& name, const std::string& kind,
                                  const nlohmann::json* expected_config, torch::nn::Module* module,
                                  torch::optim::Optimizer* optimizer);

}  // namespace maskctl::model
