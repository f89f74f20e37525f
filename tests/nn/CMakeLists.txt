qloss_add_test(test_nn LIBS qloss_nn SOURCES test_layers.cpp test_parity_nn.cpp test_checkpoint.cpp test_model.cpp test_fused.cpp
  test_gradcheck_nn.cpp)
