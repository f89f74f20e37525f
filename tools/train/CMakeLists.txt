# qloss_train: the training library (dataset samples, batches, augmentation, the step, the loop,
# config.json, trained runs and their evaluation). Never includes the commands of tools/.
add_library(qloss_train STATIC
  progress.cpp
  sample.cpp
  augment.cpp
  batch.cpp
  train_config.cpp
  train_step.cpp
  stop_signals.cpp
  inject_nan.cpp
  update_bn.cpp
  overlap.cpp
  run_records.cpp
  train_data.cpp
  shard.cpp
  trainer.cpp
  trained_model.cpp
  evaluate.cpp
)
target_link_libraries(qloss_train PUBLIC qloss_nn qloss_losses)
