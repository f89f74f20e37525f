// fixture.h: read a PyTorch parity fixture (tests/fixtures/*.safetensors, written by
// tests/fixtures/make_fixtures.py) and compare qloss results with it.
#pragma once
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/io/safetensors.h"
#include "core/tensor.h"
#include "tests/test_util.h"

namespace qloss::test {

class Fixture {
 public:
  explicit Fixture(const std::string& file) : file_(load_safetensors(fixture_path(file))) {}

  const Array& array(const std::string& name) const {
    auto it = file_.arrays.find(name);
    REQUIRE_MESSAGE(it != file_.arrays.end(), "fixture has no tensor '", name, "'");
    return it->second;
  }

  // A float tensor (requires_grad as asked) with the fixture's shape and values.
  Tensor tensor(const std::string& name, bool requires_grad = false) const {
    const Array& a = array(name);
    REQUIRE(a.dtype == "F32");
    return Tensor::from(Shape(a.shape), a.f32, requires_grad);
  }

  Indices indices(const std::string& name) const {
    const Array& a = array(name);
    REQUIRE(a.dtype == "I64");
    return Indices{Shape(a.shape), a.i64};
  }

 private:
  SafetensorsFile file_;
};

// Every element of `got` within atol + rtol |want| of the fixture tensor `want`, shapes equal.
inline void check_close(const float* got, const Shape& got_shape, const Tensor& want, const std::string& what,
                        double rtol, double atol) {
  REQUIRE_MESSAGE(got_shape == want.shape(), what, ": shape ", got_shape.str(), " vs PyTorch ", want.shape().str());
  double worst = 0.0;
  int64_t at = 0;
  for (int64_t i = 0; i < want.numel(); ++i) {
    const double diff = std::abs(double(got[i]) - want.data()[i]);
    const double err = diff == 0.0 ? 0.0 : diff / (atol + rtol * std::abs(double(want.data()[i])));
    if (err > worst || std::isnan(err)) worst = std::isnan(err) ? 1e30 : err, at = i;
  }
  CHECK_MESSAGE(worst <= 1.0, what, ": element ", at, " is ", got[at], ", PyTorch has ", want.data()[at]);
}

inline void check_close(const Tensor& got, const Tensor& want, const std::string& what, double rtol = 1e-5,
                        double atol = 1e-6) {
  check_close(got.data(), got.shape(), want, what, rtol, atol);
}

inline void check_grad_close(const Tensor& got, const Tensor& want, const std::string& what, double rtol = 1e-5,
                             double atol = 1e-6) {
  REQUIRE_MESSAGE(got.has_grad(), what, ": no gradient");
  check_close(got.grad().data(), got.shape(), want, what, rtol, atol);
}

}  // namespace qloss::test
