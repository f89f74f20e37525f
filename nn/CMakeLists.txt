# qloss_nn: modules, layers, BatchNorm, initialisation, Adam, checkpoints (on top of core).
add_library(qloss_nn STATIC
  module.cpp
  layers.cpp
  batchnorm.cpp
  init.cpp
  adam.cpp
  finite.cpp
  checkpoint.cpp
  knn.cpp
  edge_conv.cpp
  bn_relu_conv.cpp
  dgcnn.cpp
  atlasnet.cpp
  autoencoder.cpp
  update_bn.cpp
)
target_link_libraries(qloss_nn PUBLIC qloss_core)
