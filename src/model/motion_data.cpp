#include "maskctl/model/motion_data.hpp"

#include <algorithm>

#include "maskctl/core/error.hpp"
#include "maskctl/core/npy.hpp"

namespace maskctl::model {

Normaliser Normaliser::from_vectors(const std::vector<float>& m, const std::vector<float>& s) {
  if (m.size() != 263 || s.size() != 263) throw Error("normaliser: 263 means and stds expected");
  Normaliser n;
  n.mean = torch::tensor(m);
  n.std = torch::tensor(s);
  return n;
}

Normaliser Normaliser::from_dataset_dir(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw Error({dir.string()}, "dataset folder not found (maskctl data build --out DIR writes one)");
  if (!std::filesystem::exists(dir / "mean.npy"))
    throw Error({dir.string()}, "not a dataset folder: it has no mean.npy (maskctl data build --out DIR writes one)");
  NpyArray m = read_npy(dir / "mean.npy"), s = read_npy(dir / "std.npy");
  if (m.size() != 263 || s.size() != 263) throw Error({(dir / "mean.npy").string()}, "263 values expected");
  std::vector<float> sd = s.data;
  for (int i = 0; i < 4; ++i) sd[size_t(i)] /= 5.f;
  for (int i = 259; i < 263; ++i) sd[size_t(i)] /= 5.f;
  return from_vectors(m.data, sd);
}

std::vector<float> Normaliser::mean_vector() const {
  auto c = mean.contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}
std::vector<float> Normaliser::std_vector() const {
  auto c = std.contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

MotionData MotionData::load(const std::filesystem::path& dir) {
  MotionData d;
  d.norm = Normaliser::from_dataset_dir(dir);
  auto clips = data::read_dataset(dir / "dataset.bin");
  d.clips.reserve(clips.size());
  for (auto& c : clips) {
    MotionClip m;
    m.name = c.name;
    m.split = c.split;
    m.captions = c.captions;
    torch::Tensor f = torch::from_blob(c.features.data(), {c.frames - 1, 263}, torch::kFloat32).clone();
    m.features = d.norm.normalise(f);
    m.joints = torch::from_blob(c.joints.data(), {c.frames, 22, 3}, torch::kFloat32).clone();
    d.clips.push_back(std::move(m));
  }
  return d;
}

std::vector<int> MotionData::indices(data::Split s, int min_rows) const {
  std::vector<int> v;
  for (size_t i = 0; i < clips.size(); ++i)
    if (clips[i].split == s && clips[i].rows() >= min_rows) v.push_back(int(i));
  return v;
}

std::vector<int> MotionData::evaluation_clips(data::Split s, int min_rows, int samples, std::mt19937_64& rng) const {
  auto idx = indices(s, min_rows);
  idx.erase(std::remove_if(idx.begin(), idx.end(), [&](int i) { return clips[size_t(i)].name.find("#mirror") != std::string::npos; }), idx.end());
  std::shuffle(idx.begin(), idx.end(), rng);
  if (samples > 0 && int(idx.size()) > samples) idx.resize(size_t(samples));
  return idx;
}

torch::Tensor sample_windows(const MotionData& d, const std::vector<int>& pool, int batch, int window, std::mt19937_64& rng) {
  if (pool.empty()) throw Error("no clips with at least " + std::to_string(window) + " rows to sample from");
  std::vector<double> w;
  for (int i : pool) w.push_back(double(d.clips[size_t(i)].rows() - window + 1));
  std::discrete_distribution<size_t> pick(w.begin(), w.end());
  std::vector<torch::Tensor> out;
  for (int b = 0; b < batch; ++b) {
    const auto& c = d.clips[size_t(pool[pick(rng)])];
    int start = int(std::uniform_int_distribution<int>(0, c.rows() - window)(rng));
    out.push_back(c.features.narrow(0, start, window));
  }
  return torch::stack(out);
}

}  // namespace maskctl::model
