# qloss_losses: Chamfer, quadric, surface, normal and L1 losses and their weighted sum.
# Depends on core (tensors) and geometry (point-triangle distance, adjacency).
add_library(qloss_losses STATIC
  targets.cpp
  chamfer.cpp
  quadric.cpp
  surface.cpp
  normal.cpp
  l1.cpp
  combined.cpp
)
target_link_libraries(qloss_losses PUBLIC qloss_core qloss_geometry)
