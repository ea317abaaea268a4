#include <iostream>

#include "commands.hpp"
#include "maskctl/control/train_regularizer.hpp"
#include "maskctl/core/error.hpp"
#include "maskctl/model/runtime.hpp"
#include "maskctl/model/train_evaluator.hpp"
#include "maskctl/model/train_tokenizer.hpp"
#include "maskctl/model/train_transformer.hpp"

namespace maskctl::cli {

static void add_common(CLI::App* c, model::TrainOptions& o) {
  c->add_option("--data", o.data, "built dataset folder (maskctl data build)")->required();
  c->add_option("--out", o.out, "run folder for checkpoints and logs")->required();
  c->add_option("--iterations", o.iterations, "training steps")->capture_default_str();
  c->add_option("--batch", o.batch, "batch size")->capture_default_str();
  c->add_option("--lr", o.lr, "peak learning rate (warm-up, then cosine to 10%)")->capture_default_str();
  c->add_option("--warmup", o.warmup, "warm-up steps")->capture_default_str();
  c->add_option("--seed", o.seed, "random seed")->check(integer_at_least(0))->capture_default_str();
  c->add_option("--save-every", o.save_every, "checkpoint every N steps")->capture_default_str();
  c->add_option("--eval-every", o.eval_every, "validate every N steps")->capture_default_str();
  c->add_option("--log-every", o.log_every, "CSV log row every N steps")->capture_default_str();
  c->add_option("--max-minutes", o.max_minutes, "stop with a checkpoint after this many minutes (0 = no limit)");
  c->add_flag("!--no-resume", o.resume, "start afresh even if RUN/NAME.ckpt exists");
}

void add_train(CLI::App& app, Globals& g) {
  auto* t = app.add_subcommand("train", "train the tokenizer, the masked (t2m) or residual transformer, or the evaluator");
  t->require_subcommand(1);
  auto job = std::make_shared<model::TrainTokenizerJob>();
  auto* tk = t->add_subcommand("tokenizer", "train the residual-VQ tokenizer");
  add_common(tk, job->opt);
  tk->add_option("--width", job->cfg.width, "conv width")->capture_default_str();
  tk->add_option("--code-dim", job->cfg.code_dim, "code dimension")->capture_default_str();
  tk->add_option("--codes", job->cfg.codes, "codes per quantizer layer")->capture_default_str();
  tk->add_option("--quantizers", job->cfg.quantizers, "quantizer layers")->capture_default_str();
  tk->add_option("--window", job->window, "training window (rows, multiple of 4)")->capture_default_str();
  tk->add_option("--joint-weight", job->joint_weight, "weight of the loss on recovered global joints")->capture_default_str();
  tk->add_option("--contact-weight", job->contact_weight, "weight of the loss on the speed of planted feet (m/frame)")
      ->capture_default_str();
  tk->add_option("--init", job->init, "start from this tokenizer checkpoint (its configuration wins over the flags above)");
  tk->add_option("--root-weight", job->root_weight,
                 "weight of an L1 loss on the normalised yaw-rate and xz-velocity channels (the ones the root path integrates)")
      ->capture_default_str();
  tk->add_option("--bone-weight", job->bone_weight, "weight of the loss on the reconstruction's bone lengths against the data's (m)")
      ->capture_default_str();
  tk->add_option("--code-noise", job->code_noise,
                 "with --decoder-only: fraction of codes replaced at random in half of each batch (a decoder robust to sampled codes)")
      ->capture_default_str();
  tk->add_flag("--decoder-only", job->decoder_only,
               "train the decoder alone (needs --init): every clip keeps its codes, so transformers trained on them stay valid");
  tk->callback([job, &g] {
    std::cerr << model::configure_runtime(g.threads) << "\n";
    job->opt.progress = !g.quiet;
    auto r = job->Run();
    std::cout << r.summary() << "\n";
  });
  for (auto kind : {model::TrainTransformerJob::Kind::kMasked, model::TrainTransformerJob::Kind::kResidual}) {
    auto tj = std::make_shared<model::TrainTransformerJob>();
    tj->kind = kind;
    bool masked = kind == model::TrainTransformerJob::Kind::kMasked;
    auto* c = t->add_subcommand(masked ? "t2m" : "residual",
                                masked ? "train the masked transformer over layer-0 codes (text to motion)"
                                       : "train the residual transformer for quantizer layers 1..Q-1");
    add_common(c, tj->opt);
    c->add_option("--tokenizer", tj->tokenizer, "trained tokenizer checkpoint")->required();
    c->add_option("--layers", tj->cfg.layers, "encoder layers")->capture_default_str();
    c->add_option("--d-model", tj->cfg.d_model, "model width")->capture_default_str();
    c->add_option("--heads", tj->cfg.heads, "attention heads")->capture_default_str();
    c->add_option("--ff", tj->cfg.ff, "feed-forward width")->capture_default_str();
    c->add_option("--dropout", tj->cfg.dropout, "dropout")->capture_default_str();
    c->add_option("--cond-drop", tj->cond_drop, "condition dropout for CFG (default 0.1 masked, 0.2 residual)");
    c->add_option("--init", tj->init, "start from this checkpoint of the same stage (its architecture wins; --dropout applies)");
    if (masked) c->add_option("--ce-all", tj->ce_all_weight, "weight of cross-entropy on unmasked positions too (MaskControl base)");
    c->add_option("--label-smoothing", tj->label_smoothing, "label smoothing of the training cross-entropy (MoMask: 0.1); val scores plain CE")
        ->capture_default_str();
    c->callback([tj, &g] {
      std::cerr << model::configure_runtime(g.threads) << "\n";
      tj->opt.progress = !g.quiet;
      auto r = tj->Run();
      std::cout << r.summary() << "\n";
    });
  }
  auto cj = std::make_shared<control::TrainRegularizerJob>();
  auto* cc = t->add_subcommand("control", "train MaskControl's Logits Regularizer over a frozen tokenizer and masked transformer (METHOD.md 4)");
  add_common(cc, cj->opt);
  cc->add_option("--tokenizer", cj->tokenizer, "frozen tokenizer checkpoint")->required();
  cc->add_option("--t2m", cj->t2m, "frozen masked transformer checkpoint (its layers are copied)")->required();
  cc->add_option("--alpha", cj->alpha, "weight of the cross-entropy against the motion loss (a * CE + (1 - a) * L1)")->capture_default_str();
  cc->add_option("--cond-drop", cj->cond_drop, "text dropout for CFG")->capture_default_str();
  auto sampling = std::make_shared<std::string>("mixed");  // outlives this function: the callback reads it
  cc->add_option("--control", *sampling, "pelvis (the pelvis only) or mixed (pelvis, one of six joints, or cross pairs)")
      ->check(CLI::IsMember({"pelvis", "mixed"}))
      ->capture_default_str();
  cc->callback([cj, &g, sampling] {
    std::cerr << model::configure_runtime(g.threads) << "\n";
    cj->opt.progress = !g.quiet;
    cj->sampling = *sampling == "pelvis" ? control::ControlSampling::kPelvis : control::ControlSampling::kMixed;
    auto r = cj->Run();
    std::cout << r.summary() << "\n";
  });
  auto ej = std::make_shared<model::TrainEvaluatorJob>();
  auto* ec = t->add_subcommand("evaluator", "train the contrastive text-motion evaluator (train split only) for R-precision, FID, MM-Dist");
  add_common(ec, ej->opt);
  ec->add_option("--hidden", ej->cfg.hidden, "conv width and GRU state per direction")->capture_default_str();
  ec->add_option("--embed", ej->cfg.embed, "embedding size")->capture_default_str();
  ec->add_option("--word-dim", ej->cfg.word_dim, "word embedding size")->capture_default_str();
  ec->add_option("--max-rows", ej->cfg.max_rows, "longest motion crop (rows, multiple of 4)")->capture_default_str();
  ec->add_option("--margin", ej->margin, "contrastive margin for mismatched pairs")->capture_default_str();
  ec->callback([ej, &g] {
    std::cerr << model::configure_runtime(g.threads) << "\n";
    ej->opt.progress = !g.quiet;
    auto r = ej->Run();
    std::cout << r.summary() << "\n";
  });
}

}  // namespace maskctl::cli
