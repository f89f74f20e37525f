// op_list.h: the one list of ops that record a backward on the tape — core's, nn/'s fused layers
// and losses/' fused errors — as an X-macro (ggml's GGML_OP list). record() takes an Op, so no op
// can reach the tape without a row here, and a row here is held to two more tables by tests:
//   core/README.md's derivatives table has a row per op (tests/core/test_op_table.cpp),
//   a gradcheck table has a row per op: core's in tests/core/test_gradcheck.cpp, nn/'s in
//   tests/nn/test_gradcheck_nn.cpp, losses/' in tests/losses/test_losses.cpp — each checks that every
//   op of its layer has a row, and each row checks that its graph really holds that op.
// X(name, layer): name is the Op enumerator and the string on the tape; layer the folder it lives in.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>

#define QLOSS_OPS(X)                                                                                    \
  X(add, core) X(sub, core) X(mul, core) X(mul_scalar, core) X(relu, core) X(leaky_relu, core)          \
  X(tanh, core) X(square, core) X(abs, core) X(matmul, core) X(sum, core) X(batch_mean, core)           \
  X(max, core) X(reshape, core) X(permute, core) X(concat, core) X(index_select, core) X(gather, core)  \
  X(batch_norm, nn) X(batch_norm_fused, nn) X(linear, nn) X(conv1x1, nn) X(edge_conv, nn)               \
  X(conv_bn_lrelu_max, nn) X(patch_input, nn) X(bn_relu_conv, nn) X(patch_front, nn)                   \
  X(quadric_error, losses) X(surface_error, losses) X(normal_error, losses)

namespace qloss {

enum class Op : uint8_t {
#define QLOSS_OP_ENUM(name, layer) name,
  QLOSS_OPS(QLOSS_OP_ENUM)
#undef QLOSS_OP_ENUM
};

enum class OpLayer : uint8_t { core, nn, losses };

#define QLOSS_OP_ONE(name, layer) +1
inline constexpr int kOpCount = 0 QLOSS_OPS(QLOSS_OP_ONE);
#undef QLOSS_OP_ONE
// A new op: add its X() row above, a row to core/README.md's derivatives table and a gradcheck
// row to its layer's table, then raise this count.
static_assert(kOpCount == 30, "the op list changed: update core/README.md's derivatives table and the gradcheck tables");

inline constexpr std::array<std::string_view, kOpCount> kOpNames = {
#define QLOSS_OP_NAME(name, layer) #name,
    QLOSS_OPS(QLOSS_OP_NAME)
#undef QLOSS_OP_NAME
};

inline constexpr std::array<OpLayer, kOpCount> kOpLayers = {
#define QLOSS_OP_LAYER(name, layer) OpLayer::layer,
    QLOSS_OPS(QLOSS_OP_LAYER)
#undef QLOSS_OP_LAYER
};

// The op's name as the tape and the tables spell it ("edge_conv"); a null-terminated literal.
inline constexpr const char* op_name(Op op) { return kOpNames[size_t(op)].data(); }
inline constexpr OpLayer op_layer(Op op) { return kOpLayers[size_t(op)]; }

}  // namespace qloss
