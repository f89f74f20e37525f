# qloss_geometry: libigl-style free functions on meshes (V #V x 3 double, F #F x 3 int).
# Depends on Eigen and qloss_core_base only (never tensors).
file(GLOB QLOSS_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(QLOSS_GEOMETRY_SOURCES)
  add_library(qloss_geometry STATIC ${QLOSS_GEOMETRY_SOURCES})
  target_link_libraries(qloss_geometry PUBLIC qloss_core_base)
endif()

add_subdirectory(parts)
