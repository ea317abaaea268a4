#include "maskctl/model/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/core/stable_hash.hpp"

namespace maskctl::model {
namespace {
constexpr char kMagic[8] = {'M', 'S', 'K', 'C', 'K', 'P', 'T', '1'};
constexpr uint32_t kVersion = 1;

std::string archive_bytes(const torch::nn::Module& m, const torch::optim::Optimizer* opt, bool optimizer) {
  torch::serialize::OutputArchive a;
  if (!optimizer) {
    m.save(a);
  } else {
    opt->save(a);
  }
  std::ostringstream ss;
  a.save_to(ss);
  return ss.str();
}

void put_u64(std::string& b, uint64_t v) { b.append(reinterpret_cast<const char*>(&v), 8); }
uint64_t get_u64(const std::string& b, size_t p) {
  uint64_t v;
  std::memcpy(&v, b.data() + p, 8);
  return v;
}
}  // namespace

void save_checkpoint(const std::filesystem::path& path, const std::string& kind, const nlohmann::json& meta,
                     const torch::nn::Module& module, const torch::optim::Optimizer* optimizer) {
  nlohmann::json m = meta;
  m["kind"] = kind;
  std::string js = m.dump();
  std::string params = archive_bytes(module, nullptr, false);
  std::string opt = optimizer ? archive_bytes(module, optimizer, true) : std::string();
  std::string b(kMagic, 8);
  b.append(reinterpret_cast<const char*>(&kVersion), 4);
  put_u64(b, js.size());
  b += js;
  put_u64(b, params.size());
  b += params;
  put_u64(b, opt.size());
  b += opt;
  put_u64(b, fnv1a64_bytes(b.data(), b.size()));
  write_file_atomically(path, [&](std::ostream& o) { o.write(b.data(), std::streamsize(b.size())); });
}

void require_checkpoint_kind(const std::string& name, const nlohmann::json& meta, const std::string& kind) {
  if (!meta.is_object() || !meta.contains("kind") || !meta["kind"].is_string())
    throw Error({name, 0, 0, "kind"}, "checkpoint metadata has no model kind");
  const std::string found = meta["kind"];
  auto a = [](const std::string& k) { return std::string(!k.empty() && std::string("aeiou").find(k[0]) != std::string::npos ? "an '" : "a '") + k + "'"; };
  if (!kind.empty() && found != kind) throw Error({name, 0, 0, "kind"}, "checkpoint holds " + a(found) + " model, " + a(kind) + " model was expected");
}

LoadedCheckpoint parse_checkpoint(const std::string& b, const std::string& name, const std::string& kind,
                                  const nlohmann::json* expected, torch::nn::Module* module,
                                  torch::optim::Optimizer* optimizer) {
  if (b.size() < 8 + 4 + 8 * 4 || std::memcmp(b.data(), kMagic, 8) != 0)
    throw Error({name}, "not a maskctl checkpoint (magic MSKCKPT1 expected)");
  uint32_t ver;
  std::memcpy(&ver, b.data() + 8, 4);
  if (ver != kVersion) throw Error({name}, "checkpoint format version " + std::to_string(ver) + ", expected " + std::to_string(kVersion));
  if (get_u64(b, b.size() - 8) != fnv1a64_bytes(b.data(), b.size() - 8))
    throw Error({name}, "checkpoint checksum mismatch: the file is truncated or corrupt");
  size_t p = 12;
  auto section = [&](const char* what) {
    if (b.size() - 8 - p < 8) throw Error({name}, std::string("checkpoint truncated before ") + what);
    uint64_t n = get_u64(b, p);
    p += 8;
    if (n > b.size() - 8 - p) throw Error({name}, std::string("checkpoint ") + what + " section of " + std::to_string(n) + " bytes overruns the file");
    std::string s = b.substr(p, n);
    p += n;
    return s;
  };
  std::string js = section("metadata");
  LoadedCheckpoint out;
  try {
    out.meta = nlohmann::json::parse(js);
  } catch (const std::exception& e) {
    throw Error({name}, std::string("checkpoint metadata is not JSON: ") + e.what());
  }
  std::string params = section("parameters"), opt = section("optimizer state");
  require_checkpoint_kind(name, out.meta, kind);
  if (expected && (!out.meta.contains("config") || out.meta["config"] != *expected))
    throw Error({name, 0, 0, "config"}, "checkpoint configuration " + (out.meta.contains("config") ? out.meta["config"].dump() : "null") +
                                            " does not match the expected " + expected->dump());
  out.has_optimizer = !opt.empty();
  try {
    if (module) {
      torch::serialize::InputArchive a;
      std::istringstream ss(params);
      a.load_from(ss);
      module->load(a);
    }
    if (optimizer && !opt.empty()) {
      torch::serialize::InputArchive a;
      std::istringstream ss(opt);
      a.load_from(ss);
      optimizer->load(a);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    throw Error({name}, "checkpoint parameters do not fit the model: " + msg.substr(0, msg.find('\n')));
  }
  return out;
}

nlohmann::json read_checkpoint_meta(const std::filesystem::path& path, const CheckpointLimits& lim) {
  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error({path.string()}, "cannot read checkpoint: " + ec.message());
  if (size > lim.max_bytes) throw Error({path.string()}, "checkpoint of " + std::to_string(size) + " bytes exceeds the limit " + std::to_string(lim.max_bytes));
  return parse_checkpoint(read_text_file(path), path.string(), "", nullptr, nullptr, nullptr).meta;
}

LoadedCheckpoint load_checkpoint(const std::filesystem::path& path, const std::string& kind, const nlohmann::json& cfg,
                                 torch::nn::Module& module, torch::optim::Optimizer* optimizer, const CheckpointLimits& lim) {
  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  if (ec) throw Error({path.string()}, "cannot read checkpoint: " + ec.message());
  if (size > lim.max_bytes) throw Error({path.string()}, "checkpoint of " + std::to_string(size) + " bytes exceeds the limit " + std::to_string(lim.max_bytes));
  return parse_checkpoint(read_text_file(path), path.string(), kind, &cfg, &module, optimizer);
}

bool fingerprints_match(double recorded, double computed) {
  return std::abs(recorded - computed) <= 1e-9 * std::max(1.0, std::abs(computed));
}

double parameter_fingerprint(const torch::nn::Module& module) {
  torch::NoGradGuard ng;
  double f = 0;
  int64_t i = 0;
  for (const auto& p : module.parameters()) {
    torch::Tensor d = p.detach().to(torch::kDouble);
    f += double(++i) * d.sum().item<double>() + d.pow(2).sum().item<double>();
  }
  return f;
}

}  // namespace maskctl::model
