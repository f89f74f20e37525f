qloss_add_test(test_losses LIBS qloss_losses SOURCES test_losses.cpp test_losses_parity.cpp)
