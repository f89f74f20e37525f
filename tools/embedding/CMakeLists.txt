# qloss_embedding: a trained run's latents, their quality report and their 2-D map.
add_library(qloss_embedding STATIC
  embedding.cpp
  embedding_quality.cpp
  embedding_map.cpp
)
target_link_libraries(qloss_embedding PUBLIC qloss_train qloss_prep qloss_render)
