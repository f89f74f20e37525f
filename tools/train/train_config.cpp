// train_config.cpp: TrainConfig <-> config.json (every setting of a run, so --resume needs no flags).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/io/json.h"
#include "core/io/file_bytes.h"
#include "tools/train/train_config.h"

namespace qloss {

static const char* kTerms[] = {"chamfer", "quadric", "surface", "normal", "l1"};

static double* term(LossWeights& w, const std::string& name) {
  double* slots[] = {&w.chamfer, &w.quadric, &w.surface, &w.normal, &w.l1};
  for (int i = 0; i < 5; ++i)
    if (name == kTerms[i]) return slots[i];
  return nullptr;
}

LossWeights parse_loss_weights(const std::string& spec) {
  LossWeights w{0, 0, 0, 0, 0};
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t eq = item.find('=');
    QLOSS_CHECK(eq != std::string::npos, "--loss: '", item, "' is not name=weight (names: chamfer, quadric, surface, normal, l1)");
    double* slot = term(w, item.substr(0, eq));
    QLOSS_CHECK(slot, "--loss: unknown term '", item.substr(0, eq), "' (names: chamfer, quadric, surface, normal, l1)");
    const std::string value = item.substr(eq + 1);
    size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    QLOSS_CHECK(used == value.size() && !value.empty() && std::isfinite(v) && v >= 0.0, "--loss: weight '", value,
                "' of ", item.substr(0, eq), " is not a number >= 0");
    *slot = v;
  }
  QLOSS_CHECK(w.chamfer + w.quadric + w.surface + w.normal + w.l1 > 0.0, "--loss: every weight is 0 in '", spec, "'");
  return w;
}

std::string format_loss_weights(const LossWeights& w) {
  LossWeights copy = w;
  std::ostringstream s;
  for (int i = 0; i < 5; ++i) s << (i ? "," : "") << kTerms[i] << "=" << *term(copy, kTerms[i]);
  return s.str();
}

std::string config_to_json(const TrainConfig& c) {
  Json m = Json::object();
  m.set("preset", Json::string(c.model.preset));
  m.set("k", Json::integer(c.model.k));
  Json widths = Json::array();
  for (int64_t w : c.model.edge_widths) widths.push_back(Json::integer(w));
  m.set("edge_widths", widths);
  m.set("embedding", Json::integer(c.model.embedding));
  m.set("latent", Json::integer(c.model.latent));
  m.set("patches", Json::integer(c.model.patches));
  m.set("points", Json::integer(c.model.points));
  if (c.model.encoder_points > 0) m.set("encoder_points", Json::integer(c.model.encoder_points));  // absent: all
  Json j = Json::object();
  j.set("qloss_version", Json::string(QLOSS_VERSION));
  j.set("data", Json::string(c.data));
  if (!c.more_data.empty()) {
    Json more = Json::array();
    for (const std::string& d : c.more_data) more.push_back(Json::string(d));
    j.set("more_data", more);
  }
  j.set("model", m);
  j.set("loss", Json::string(format_loss_weights(c.weights)));
  j.set("reduction", Json::string(c.reduction == Reduction::PaperSum ? "paper" : "mean"));
  j.set("l1_reduction", Json::string(c.l1_reduction == Reduction::Mean ? "mean" : "same"));
  j.set("normals", Json::string(c.normals == NormalWeighting::Uniform ? "uniform" : "area"));
  j.set("init", Json::string(c.init));
  if (c.bn_stats != "ema") j.set("bn_stats", Json::string(c.bn_stats));  // absent: ema
  if (c.kernels != Kernels::fast) j.set("kernels", Json::string(kernels_name(c.kernels)));  // absent: fast
  j.set("epochs", Json::integer(c.epochs));
  j.set("batch", Json::integer(c.batch));
  j.set("lr", Json::number(c.lr));
  j.set("lr_step", Json::integer(c.lr_step));
  if (c.time_budget > 0) j.set("time_budget_seconds", Json::number(c.time_budget));  // absent once chosen
  if (c.lr_step_fraction > 0) j.set("lr_step_fraction", Json::number(c.lr_step_fraction));
  j.set("lr_decay", Json::number(c.lr_decay));
  j.set("weight_decay", Json::number(c.weight_decay));
  // absent: the default; "off" or seconds
  if (c.checkpoint_every != kCheckpointEveryDefault)
    j.set("checkpoint_every", c.checkpoint_every < 0 ? Json::string("off") : Json::number(c.checkpoint_every));
  j.set("augment", Json::boolean(c.augment));
  j.set("seed", Json::integer(c.seed));
  if (!c.calibration.empty()) j.set("calibration", Json::string(c.calibration));
  if (!c.init_from.empty()) j.set("init_from", Json::string(c.init_from));
  return to_json(j, 2) + "\n";
}

namespace {

// The member `key` of `j` as an integer in [lo, hi] (integer_in) or a number in [lo, hi] (real_in).
int64_t integer_in(const Json& j, const char* key, int64_t lo, int64_t hi) {
  const int64_t x = j.at(key).as_int64();
  QLOSS_CHECK(lo <= x && x <= hi, "'", key, "' must be in [", lo, ", ", hi, "], found ", x);
  return x;
}

double real_in(const Json& j, const char* key, double lo, double hi) {
  const double x = j.at(key).as_double();
  QLOSS_CHECK(lo <= x && x <= hi, "'", key, "' must be in [", lo, ", ", hi, "], found ", x);
  return x;
}

// The member `key` of `j`: a string that is one of `choices`.
std::string choice(const Json& j, const char* key, std::initializer_list<const char*> choices) {
  const std::string& s = j.at(key).as_string();
  std::string names;
  for (const char* c : choices) {
    if (s == c) return s;
    names += std::string(names.empty() ? "" : " or ") + c;
  }
  fail("'", key, "' must be ", names, ", found '", s, "'");
}

}  // namespace

// The ranges are those of the train flags (train.cpp); widths and embedding as latent.
TrainConfig config_from_json(const std::string& text, const std::string& path) {
  const Json j = parse_json(text, path);
  TrainConfig c;
  try {
    const Json& m = j.at("model");
    c.model.preset = m.at("preset").as_string();  // a label: the sizes below make the model
    c.model.k = integer_in(m, "k", 1, 1000);
    const auto& w = m.at("edge_widths").as_array();
    QLOSS_CHECK(w.size() == 4, "model.edge_widths must list 4 widths");
    for (size_t i = 0; i < 4; ++i) {
      c.model.edge_widths[i] = w[i].as_int64();
      QLOSS_CHECK(1 <= c.model.edge_widths[i] && c.model.edge_widths[i] <= (1 << 16),
                  "model.edge_widths must be in [1, 65536], found ", c.model.edge_widths[i]);
    }
    c.model.embedding = integer_in(m, "embedding", 1, 1 << 16);
    c.model.latent = integer_in(m, "latent", 2, 1 << 16);
    c.model.patches = integer_in(m, "patches", 1, 10000);
    c.model.points = integer_in(m, "points", 1, 1 << 22);
    QLOSS_CHECK(c.model.points % c.model.patches == 0, "model.points (", c.model.points,
                ") must be a multiple of model.patches (", c.model.patches, ")");
    if (m.find("encoder_points")) c.model.encoder_points = integer_in(m, "encoder_points", 1, 1 << 22);
    c.data = j.at("data").as_string();
    if (j.find("more_data"))
      for (const Json& d : j.at("more_data").as_array()) c.more_data.push_back(d.as_string());
    if (j.find("calibration")) c.calibration = j.at("calibration").as_string();
    if (j.find("init_from")) c.init_from = j.at("init_from").as_string();
    c.weights = parse_loss_weights(j.at("loss").as_string());
    c.reduction = choice(j, "reduction", {"paper", "mean"}) == "mean" ? Reduction::Mean : Reduction::PaperSum;
    // Absent in runs made before these fields existed: they then resume as they were trained.
    if (j.find("l1_reduction")) {
      if (choice(j, "l1_reduction", {"same", "mean"}) == "mean") c.l1_reduction = Reduction::Mean;
    }
    if (j.find("normals"))
      c.normals = choice(j, "normals", {"area", "uniform"}) == "uniform" ? NormalWeighting::Uniform : NormalWeighting::Area;
    c.init = choice(j, "init", {"paper", "pytorch"});
    if (j.find("bn_stats")) c.bn_stats = choice(j, "bn_stats", {"ema", "recompute"});
    if (j.find("kernels")) c.kernels = choice(j, "kernels", {"plain", "fast"}) == "plain" ? Kernels::plain : Kernels::fast;
    c.epochs = integer_in(j, "epochs", 0, 1000000);
    c.batch = integer_in(j, "batch", 2, 100000);
    c.lr = real_in(j, "lr", 1e-12, 10.0);
    c.lr_step = integer_in(j, "lr_step", 1, 1000000);
    if (j.find("time_budget_seconds")) c.time_budget = real_in(j, "time_budget_seconds", 1.0, 1e9);
    if (j.find("lr_step_fraction")) c.lr_step_fraction = real_in(j, "lr_step_fraction", 1e-6, 1.0);
    c.lr_decay = real_in(j, "lr_decay", 0.0, 1.0);
    c.weight_decay = real_in(j, "weight_decay", 0.0, 10.0);
    if (j.find("checkpoint_every"))
      c.checkpoint_every = j.at("checkpoint_every").is_string() ? (choice(j, "checkpoint_every", {"off"}), -1.0)
                                                               : real_in(j, "checkpoint_every", 0.0, 1e9);
    c.augment = j.at("augment").as_bool();
    c.seed = integer_in(j, "seed", 0, std::numeric_limits<int64_t>::max());
  } catch (const Error& e) {
    fail(path, ": ", e.what());
  }
  return c;
}

TrainConfig load_config(const std::string& path) { return config_from_json(read_file_bytes(path), path); }

void settle_time_budget(TrainConfig& c, double setup_seconds, int64_t epoch, double epoch_seconds) {
  const double fit = std::floor((c.time_budget - setup_seconds) / std::max(epoch_seconds, 1e-9));
  c.epochs = std::clamp<int64_t>(int64_t(std::min(fit, 1e9)), 1, std::max<int64_t>(c.epochs, 1));
  if (c.lr_step_fraction > 0) c.lr_step = std::max<int64_t>(1, std::llround(c.lr_step_fraction * double(c.epochs)));
  char schedule[96] = "";
  if (c.lr_step_fraction > 0)
    std::snprintf(schedule, sizeof schedule, "; the lr x %g every %lld epochs", c.lr_decay, (long long)c.lr_step);
  std::fprintf(stderr, "--time-budget %.0fs: loading took %.1fs and epoch %lld %.1fs, so %lld epochs%s (config.json)\n",
               c.time_budget, setup_seconds, (long long)epoch, epoch_seconds, (long long)c.epochs, schedule);
  c.time_budget = c.lr_step_fraction = 0.0;
}

}  // namespace qloss
