# qloss_losses: Chamfer and quadric losses, the comparison losses (compare/: surface, normal, L1) and
# their weighted sum.
# Depends on core (tensors) and geometry (point-triangle distance, adjacency).
add_library(qloss_losses STATIC
  targets.cpp
  chamfer.cpp
  quadric.cpp
  compare/mesh_topology.cpp
  compare/surface.cpp
  compare/normal.cpp
  compare/l1.cpp
  combined.cpp
)
target_link_libraries(qloss_losses PUBLIC qloss_core qloss_geometry)
