qloss_add_test(test_core_base LIBS qloss_core_base SOURCES test_json.cpp test_safetensors.cpp)
qloss_add_test(test_core LIBS qloss_core SOURCES
  test_tensor.cpp test_gradcheck.cpp test_determinism.cpp test_parity.cpp)
