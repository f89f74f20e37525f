qloss_add_test(test_core_base LIBS qloss_core_base SOURCES test_json.cpp test_safetensors.cpp)
qloss_add_test(test_core LIBS qloss_core SOURCES
  test_tensor.cpp test_gradcheck.cpp test_determinism.cpp test_parity.cpp
  test_gemm.cpp test_op_table.cpp test_profile.cpp)
# Failing writes (file-size limit, a full tmpfs) and folder locks (issue #18).
qloss_add_test(test_core_files LIBS qloss_core_base SOURCES test_files.cpp)
