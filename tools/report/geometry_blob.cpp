// geometry_blob.cpp: 16-bit quantised positions, uint32 triangles, uint8 labels as base64 (geometry_blob.h).
#include "tools/report/geometry_blob.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "tools/report/html_text.h"

namespace qloss {

static void put_le(std::string& bytes, uint64_t v, int n) {
  for (int k = 0; k < n; ++k) bytes += char((v >> (8 * k)) & 0xFF);
}

static Json triple(const Eigen::RowVector3d& v) {
  Json a = Json::array();
  for (int k = 0; k < 3; ++k) a.push_back(Json::number(v[k]));
  return a;
}

Json positions_blob(const MatrixX3d& P) {
  QLOSS_CHECK(P.allFinite(), "report: positions must be finite");
  Eigen::RowVector3d lo = Eigen::RowVector3d::Zero(), hi = Eigen::RowVector3d::Ones();
  if (P.rows() > 0) {
    lo = P.colwise().minCoeff();
    hi = P.colwise().maxCoeff();
  }
  std::string bytes;
  bytes.reserve(size_t(P.rows()) * 6);
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double range = hi[k] - lo[k];
      put_le(bytes, range > 0 ? uint64_t(std::lround(65535.0 * (P(i, k) - lo[k]) / range)) : 0, 2);
    }
  Json j = Json::object();
  j.set("n", Json::integer(P.rows()));
  j.set("lo", triple(lo));
  j.set("hi", triple(hi));
  j.set("q", Json::string(base64(bytes)));
  return j;
}

Json triangles_blob(const MatrixX3i& F) {
  std::string bytes;
  bytes.reserve(size_t(F.rows()) * 12);
  for (Eigen::Index i = 0; i < F.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      QLOSS_CHECK(F(i, k) >= 0, "report: negative vertex index in face ", i);
      put_le(bytes, uint64_t(F(i, k)), 4);
    }
  Json j = Json::object();
  j.set("n", Json::integer(F.rows()));
  j.set("q", Json::string(base64(bytes)));
  return j;
}

Json labels_blob(const std::vector<int>& labels) {
  std::string bytes;
  for (int v : labels) {
    QLOSS_CHECK(v >= 0 && v < 256, "report: a label must be in [0, 255], got ", v);
    bytes += char(v);
  }
  Json j = Json::object();
  j.set("n", Json::integer(int64_t(labels.size())));
  j.set("q", Json::string(base64(bytes)));
  return j;
}

// The inverse of base64(), for the test helper below.
static std::string unbase64(const std::string& text) {
  std::string out;
  uint32_t v = 0;
  int bits = 0;
  for (char c : text) {
    int d = c >= 'A' && c <= 'Z' ? c - 'A' : c >= 'a' && c <= 'z' ? c - 'a' + 26 : c >= '0' && c <= '9' ? c - '0' + 52
          : c == '+' ? 62 : c == '/' ? 63 : -1;
    if (d < 0) continue;  // '=' padding
    v = v << 6 | uint32_t(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += char((v >> bits) & 0xFF);
    }
  }
  return out;
}

MatrixX3d dequantised(const Json& blob) {
  const std::string bytes = unbase64(blob.at("q").as_string());
  const int64_t n = blob.at("n").as_int64();
  QLOSS_CHECK(int64_t(bytes.size()) == 6 * n, "report: a positions blob of ", n, " points holds ", bytes.size(), " bytes");
  MatrixX3d P(n, 3);
  for (int64_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      const size_t at = size_t(6 * i + 2 * k);
      const double q = double(uint8_t(bytes[at]) | uint8_t(bytes[at + 1]) << 8);
      const double lo = blob.at("lo").as_array()[k].as_double(), hi = blob.at("hi").as_array()[k].as_double();
      P(i, k) = lo + q / 65535.0 * (hi - lo);
    }
  return P;
}

}  // namespace qloss
