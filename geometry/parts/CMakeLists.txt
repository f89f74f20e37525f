# qloss_parts: the procedural CAD-like parts of `qloss prep --synthetic` (on top of qloss_geometry).
add_library(qloss_parts STATIC
  parts.cpp
  parts_profile.cpp
  triangulate_profile.cpp
  parts_solids.cpp
  parts_extruded.cpp
  parts_revolved.cpp
)
target_link_libraries(qloss_parts PUBLIC qloss_geometry)
