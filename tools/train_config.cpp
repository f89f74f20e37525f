// train_config.cpp: TrainConfig <-> config.json (every setting of a run, so --resume needs no flags).
#include <cstdio>

#include "core/error.h"
#include "core/json.h"
#include "tools/trainer.h"

namespace qloss {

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
  Json j = Json::object();
  j.set("qloss_version", Json::string(QLOSS_VERSION));
  j.set("data", Json::string(c.data));
  j.set("model", m);
  j.set("loss", Json::string(format_loss_weights(c.weights)));
  j.set("reduction", Json::string(c.reduction == Reduction::PaperSum ? "paper" : "mean"));
  j.set("init", Json::string(c.init));
  j.set("epochs", Json::integer(c.epochs));
  j.set("batch", Json::integer(c.batch));
  j.set("lr", Json::number(c.lr));
  j.set("lr_step", Json::integer(c.lr_step));
  j.set("lr_decay", Json::number(c.lr_decay));
  j.set("weight_decay", Json::number(c.weight_decay));
  j.set("augment", Json::boolean(c.augment));
  j.set("seed", Json::integer(c.seed));
  return to_json(j, 2) + "\n";
}

TrainConfig config_from_json(const std::string& text, const std::string& path) {
  const Json j = parse_json(text, path);
  TrainConfig c;
  try {
    const Json& m = j.at("model");
    c.model.preset = m.at("preset").as_string();
    c.model.k = m.at("k").as_int64();
    const auto& w = m.at("edge_widths").as_array();
    QLOSS_CHECK(w.size() == 4, "model.edge_widths must list 4 widths");
    for (size_t i = 0; i < 4; ++i) c.model.edge_widths[i] = w[i].as_int64();
    c.model.embedding = m.at("embedding").as_int64();
    c.model.latent = m.at("latent").as_int64();
    c.model.patches = m.at("patches").as_int64();
    c.model.points = m.at("points").as_int64();
    c.data = j.at("data").as_string();
    c.weights = parse_loss_weights(j.at("loss").as_string());
    c.reduction = j.at("reduction").as_string() == "mean" ? Reduction::Mean : Reduction::PaperSum;
    c.init = j.at("init").as_string();
    c.epochs = j.at("epochs").as_int64();
    c.batch = j.at("batch").as_int64();
    c.lr = j.at("lr").as_double();
    c.lr_step = j.at("lr_step").as_int64();
    c.lr_decay = j.at("lr_decay").as_double();
    c.weight_decay = j.at("weight_decay").as_double();
    c.augment = j.at("augment").as_bool();
    c.seed = j.at("seed").as_int64();
  } catch (const Error& e) {
    fail(path, ": ", e.what());
  }
  return c;
}

}  // namespace qloss
