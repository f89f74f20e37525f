# qloss_render: images, our PNG writer, the bitmap font, the mesh / point rasteriser and the
# pictures built on it (comparison grids, sharp-edge pictures, figure grids, loss curves). On top of geometry.
add_library(qloss_render STATIC
  image.cpp
  deflate.cpp
  png.cpp
  font.cpp
  render.cpp
  comparison.cpp
  sharp_picture.cpp
  figure_grid.cpp
  metrics_csv.cpp
  loss_curves.cpp
)
target_link_libraries(qloss_render PUBLIC qloss_geometry)
