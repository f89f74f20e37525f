# qloss_nn: modules, layers, BatchNorm, initialisation, Adam, checkpoints (on top of core); the
# plain model, and in fast/ the fused kernels of the fast tier (core/kernels.h).
add_library(qloss_nn STATIC
  module.cpp
  layers.cpp
  batchnorm.cpp
  adam.cpp
  finite.cpp
  checkpoint.cpp
  knn.cpp
  edge_conv.cpp
  dgcnn.cpp
  atlasnet.cpp
  autoencoder.cpp
  fast/batch_norm_fused.cpp
  fast/layers_fused.cpp
  fast/knn_fast.cpp
  fast/edge_conv_fused.cpp
  fast/bn_relu_conv.cpp
  fast/patch_fused.cpp
)
target_link_libraries(qloss_nn PUBLIC qloss_core)
