add_subdirectory(io)

# qloss_core_base: the small utilities that every layer may use (errors, RNG, parallel loops,
# stage timers) and the file formats of io/. geometry/ links only this, never tensors.
add_library(qloss_core_base STATIC
  rng.cpp
  profile.cpp
  batch_comm.cpp
)
target_link_libraries(qloss_core_base PUBLIC Eigen3::Eigen qloss_openmp qloss_io)

# qloss_core: tensors and reverse-mode autodiff, one file per op family.
add_library(qloss_core STATIC
  tensor.cpp
  autograd.cpp
  fast/wave_sweep.cpp
  elementwise.cpp
  fast/gemm_kernel.cpp
  matmul.cpp
  reduce.cpp
  shape_ops.cpp
  index_ops.cpp
)
target_link_libraries(qloss_core PUBLIC qloss_core_base)
