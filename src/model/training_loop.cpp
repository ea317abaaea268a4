#include "maskctl/model/training_loop.hpp"

#include <iostream>
#include <sstream>

#include "maskctl/core/error.hpp"
#include "maskctl/core/progress.hpp"
#include "maskctl/model/checkpoint.hpp"

namespace maskctl::model {

namespace {

std::string join_columns(const std::vector<std::string>& a) {
  std::string s;
  for (const auto& c : a) s += "," + c;
  return s;
}

}  // namespace

TrainingResult run_training_loop(const TrainOptions& opt, const nlohmann::json& config, torch::nn::Module& module,
                             torch::optim::Optimizer& optimizer, const TrainingLoop& loop,
                             std::chrono::steady_clock::time_point started) {
  if (loop.val_columns.empty()) throw Error("training loop " + loop.name + ": no validation column");
  const auto ckpt = opt.out / (loop.name + ".ckpt"), best = opt.out / (loop.name + "_best.ckpt"),
             log = opt.out / (loop.name + "_log.csv");
  const std::string best_key = "best_" + loop.val_columns[0];
  int64_t step = 0;
  double best_val = 1e30;
  if (opt.resume && std::filesystem::exists(ckpt)) {
    auto l = load_checkpoint(ckpt, loop.name, config, module, &optimizer);
    step = l.meta.value("step", int64_t(0));
    best_val = l.meta.value(best_key, 1e30);
    std::cerr << loop.name << ": resumed at step " << step << " from " << ckpt.string() << "\n";
  }
  auto meta = [&](int64_t s) {
    nlohmann::json m = loop.meta ? loop.meta() : nlohmann::json::object();
    m["config"] = config;
    m["step"] = s;
    m[best_key] = best_val;
    m["batch"] = opt.batch;
    m["lr"] = opt.lr;
    m["seed"] = opt.seed;
    return m;
  };
  const std::string header = "step,loss" + join_columns(loop.log_columns) + ",lr" + join_columns(loop.val_columns);
  const std::string empty_train_cells(loop.log_columns.size() + 2, ',');  // loss, extras, lr
  const std::string empty_val_cells(loop.val_columns.size(), ',');
  module.train();
  Progress bar("train " + loop.name, opt.iterations, opt.progress);
  bar.resume_at(step);
  TrainingResult r;
  r.name = loop.name;
  r.val_columns = loop.val_columns;
  double ema = 0;
  int64_t steps_this_run = 0;
  install_stop_handler();
  while (step < opt.iterations) {
    if (stop_requested()) {
      r.interrupted = true;
      break;
    }
    if (opt.max_minutes > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() > opt.max_minutes * 60)
      break;
    std::mt19937_64 rng(opt.seed * 0x9E3779B97F4A7C15ull + uint64_t(step));
    torch::manual_seed(opt.seed + uint64_t(step) * 7919);
    StepReport s = loop.step(rng);
    const double lr = learning_rate(opt, step);
    for (auto& g : optimizer.param_groups()) g.options().set_lr(lr);
    optimizer.zero_grad();
    s.loss.backward();
    optimizer.step();
    ++step;
    const double lv = s.loss.item<double>();
    ema = steps_this_run++ == 0 ? lv : 0.98 * ema + 0.02 * lv;
    r.final_loss = lv;
    std::ostringstream note;
    note.precision(4);
    note << "loss " << ema << (s.note.empty() ? "" : " ") << s.note;
    bar.advance(1, note.str());
    if (step % opt.log_every == 0 || step == 1) {
      std::ostringstream row;
      row << step << "," << lv;
      for (double v : s.log_values) row << "," << v;
      row << "," << lr << empty_val_cells;
      append_csv(log, header, row.str());
    }
    if (step % opt.eval_every == 0 || step == opt.iterations) {
      std::vector<double> v;
      {
        torch::NoGradGuard ng;
        module.eval();
        v = loop.validate();
        module.train();
      }
      if (v.size() != loop.val_columns.size()) throw Error("training loop " + loop.name + ": validation returned the wrong number of values");
      std::ostringstream row, msg;
      row << step << empty_train_cells;
      msg << "\n" << loop.name << " step " << step << ":";
      for (size_t k = 0; k < v.size(); ++k) {
        row << "," << v[k];
        msg << " " << loop.val_columns[k] << " " << v[k];
      }
      append_csv(log, header, row.str());
      r.last_val = v;
      if (v[0] < best_val) {
        best_val = v[0];
        save_checkpoint(best, loop.name, meta(step), module);
      }
      std::cerr << msg.str() << " (best " << best_val << ")\n";
    }
    if (step % opt.save_every == 0) save_checkpoint(ckpt, loop.name, meta(step), module, &optimizer);
  }
  save_checkpoint(ckpt, loop.name, meta(step), module, &optimizer);
  bar.finish();
  r.steps = step;
  r.best_val = best_val;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace maskctl::model
