# qloss_experiment: the paper's Table 1, one ordinary training run per row, evaluated and drawn.
add_library(qloss_experiment STATIC
  experiment.cpp
  paired_stats.cpp
  summary_data.cpp
  summary.cpp
  summary_paired.cpp
  eval_record.cpp
)
target_link_libraries(qloss_experiment PUBLIC qloss_train qloss_render)
