# qloss_prep: meshes (files or generated parts) to a dataset folder of prepared samples.
add_library(qloss_prep STATIC
  prep_split.cpp
  prep_sources.cpp
  prep_memory.cpp
  prep_pipeline.cpp
  prep_summary.cpp
  sample_annotation.cpp
)
target_link_libraries(qloss_prep PUBLIC qloss_train qloss_parts)
