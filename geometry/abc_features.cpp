// abc_features.cpp: the YAML subset of ABC's features files, their sharp curves, and the curves
// in a sample's frame (see abc_features.h).
#include "geometry/abc_features.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <utility>

#include "core/error.h"
#include "core/io/file_bytes.h"

namespace qloss {
namespace {

// A parsed YAML node; scalars are kept as text. `at` is the byte offset of its first character.
struct YamlNode {
  enum Kind { kScalar, kSequence, kMapping } kind = kScalar;
  std::string text;               // a scalar's text (empty for a missing value)
  std::vector<std::string> keys;  // a mapping's keys
  std::vector<YamlNode> items;    // a sequence's items, or a mapping's values (one per key)
  size_t at = 0;

  const YamlNode* find(const std::string& key) const {
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return &items[i];
    return nullptr;
  }
};

int line_at(const std::string& s, size_t offset) {
  return 1 + int(std::count(s.begin(), s.begin() + std::ptrdiff_t(std::min(offset, s.size())), '\n'));
}

class YamlParser {
 public:
  YamlParser(const std::string& text, const std::string& name) : s_(text), name_(name) {}

  YamlNode parse() {
    YamlNode root = block(0, 0);
    skip_blank();
    if (i_ < s_.size()) error("expected the end of the document, found more at lower indentation");
    return root;
  }

 private:
  const std::string& s_;
  const std::string& name_;
  size_t i_ = 0;

  [[noreturn]] void error(const std::string& what) const { fail(name_, ":", line_at(s_, i_), ": ", what); }
  bool at_end() const { return i_ >= s_.size(); }
  char peek(size_t ahead = 0) const { return i_ + ahead < s_.size() ? s_[i_ + ahead] : '\0'; }
  static bool blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\0'; }
  size_t column() const {
    const size_t nl = i_ == 0 ? std::string::npos : s_.rfind('\n', i_ - 1);
    return nl == std::string::npos ? i_ : i_ - nl - 1;
  }
  void skip_comment() {
    while (!at_end() && peek() != '\n') ++i_;
  }
  // Spaces, line breaks, comments and document markers.
  void skip_blank() {
    while (!at_end()) {
      const char c = peek();
      if (c == ' ' || c == '\r' || c == '\n') {
        ++i_;
      } else if (c == '\t') {
        if (column() == 0) error("tabs cannot indent YAML");
        ++i_;
      } else if (c == '#') {
        skip_comment();
      } else if (column() == 0 && (s_.compare(i_, 3, "---") == 0 || s_.compare(i_, 3, "...") == 0) && blank(peek(3))) {
        i_ += 3;
      } else {
        break;
      }
    }
  }
  // Spaces and a comment on the current line.
  void skip_inline() {
    while (peek() == ' ' || peek() == '\t' || peek() == '\r') ++i_;
    if (peek() == '#') skip_comment();
  }
  bool sequence_dash() const { return peek() == '-' && blank(peek(1)); }
  void enter(int depth) const {
    if (depth > 200) error("nesting deeper than 200 levels");
  }
  YamlNode node(YamlNode::Kind kind) const {
    YamlNode n;
    n.kind = kind;
    n.at = i_;
    return n;
  }

  YamlNode quoted() {
    YamlNode n = node(YamlNode::kScalar);
    const char q = peek();
    for (++i_;; ++i_) {
      if (at_end()) error(std::string("unterminated ") + q + "-quoted string");
      if (q == '"' && peek() == '\\' && i_ + 1 < s_.size()) {
        n.text += s_[++i_];
      } else if (q == '\'' && peek() == '\'' && peek(1) == '\'') {
        n.text += s_[++i_];
      } else if (peek() == q) {
        ++i_;
        return n;
      } else {
        n.text += peek();
      }
    }
  }
  // A plain scalar up to the end of the line, a ": " (when `key`), or (in flow) one of ,[]{}.
  YamlNode plain(bool flow, bool key) {
    YamlNode n = node(YamlNode::kScalar);
    const size_t start = i_;
    while (!at_end() && peek() != '\n') {
      const char c = peek();
      if (c == ':' && blank(peek(1)) && (key || flow)) break;
      if (c == '#' && i_ > start && (s_[i_ - 1] == ' ' || s_[i_ - 1] == '\t')) break;
      if (flow && (c == ',' || c == '[' || c == ']' || c == '{' || c == '}')) break;
      ++i_;
    }
    size_t end = i_;
    while (end > start && (s_[end - 1] == ' ' || s_[end - 1] == '\t' || s_[end - 1] == '\r')) --end;
    n.text = s_.substr(start, end - start);
    return n;
  }
  YamlNode scalar(bool flow, bool key) { return peek() == '"' || peek() == '\'' ? quoted() : plain(flow, key); }

  // Whether the current line, from here, starts with a mapping key ("key:" then a blank).
  bool key_ahead() const {
    size_t k = i_;
    if (s_[k] == '"' || s_[k] == '\'') {  // a quoted key: the closing quote, then ':' and a blank
      const char q = s_[k];
      for (++k; k < s_.size() && s_[k] != q && s_[k] != '\n'; ++k) {
      }
      return k + 1 < s_.size() && s_[k] == q && s_[k + 1] == ':' && (k + 2 == s_.size() || blank(s_[k + 2]));
    }
    for (; k < s_.size() && s_[k] != '\n'; ++k)
      if (s_[k] == ':' && (k + 1 == s_.size() || blank(s_[k + 1]))) return true;
    return false;
  }

  // Any node whose first token is at column >= min_col; a missing one is an empty scalar.
  YamlNode block(size_t min_col, int depth) {
    enter(depth);
    skip_blank();
    if (at_end() || column() < min_col) return node(YamlNode::kScalar);
    const size_t col = column();
    if (peek() == '[' || peek() == '{') return flow(depth + 1);
    if (sequence_dash()) return block_sequence(col, depth + 1);
    if (key_ahead()) return block_mapping(col, depth + 1);
    return scalar(false, false);
  }

  YamlNode block_sequence(size_t col, int depth) {
    YamlNode n = node(YamlNode::kSequence);
    for (;;) {
      skip_blank();
      if (at_end() || column() < col) break;
      if (column() > col) error("unexpected indentation in a sequence");
      if (!sequence_dash()) break;  // a mapping key at the sequence's column (its parent's next key)
      ++i_;
      n.items.push_back(block(col + 1, depth));
    }
    return n;
  }

  YamlNode block_mapping(size_t col, int depth) {
    YamlNode n = node(YamlNode::kMapping);
    for (;;) {
      skip_blank();
      if (at_end() || column() < col) break;
      if (column() > col) error("unexpected indentation in a mapping");
      if (sequence_dash()) break;
      std::string key = scalar(false, true).text;
      if (peek() != ':') error("expected ':' after the key '" + key + "'");
      ++i_;
      skip_inline();
      YamlNode value = node(YamlNode::kScalar);
      if (at_end() || peek() == '\n') {  // the value is on the next lines: deeper, or a sequence here
        skip_blank();
        if (!at_end() && (column() > col || (column() == col && sequence_dash())))
          value = column() > col ? block(col + 1, depth) : block_sequence(col, depth + 1);
      } else {  // on this line, and nothing after it
        value = peek() == '[' || peek() == '{' ? flow(depth + 1) : scalar(false, false);
        skip_inline();
        if (!at_end() && peek() != '\n') error("expected the end of the line after the value of '" + key + "'");
      }
      n.keys.push_back(std::move(key));
      n.items.push_back(std::move(value));
    }
    return n;
  }

  YamlNode flow(int depth) {
    enter(depth);
    const char close = peek() == '[' ? ']' : '}';
    YamlNode n = node(close == ']' ? YamlNode::kSequence : YamlNode::kMapping);
    ++i_;
    for (;;) {
      skip_blank();
      if (at_end()) error(std::string("expected '") + close + "' before the end of the file");
      if (peek() == close) {
        ++i_;
        return n;
      }
      if (n.kind == YamlNode::kMapping) {
        n.keys.push_back(scalar(true, true).text);
        skip_blank();
        if (peek() != ':') error("expected ':' after the key '" + n.keys.back() + "'");
        ++i_;
      }
      skip_blank();
      n.items.push_back(peek() == '[' || peek() == '{' ? flow(depth + 1) : scalar(true, false));
      skip_blank();
      if (at_end()) error(std::string("expected '") + close + "' before the end of the file");
      if (peek() == ',') {
        ++i_;
      } else if (peek() != close) {
        error(std::string("expected ',' or '") + close + "'");
      }
    }
  }
};

}  // namespace

std::vector<FeatureCurve> parse_abc_features(const std::string& text, const std::string& what) {
  const YamlNode root = YamlParser(text, what).parse();
  auto where = [&](const YamlNode& n) { return what + ":" + std::to_string(line_at(text, n.at)) + ": "; };
  const YamlNode* curves = root.kind == YamlNode::kMapping ? root.find("curves") : nullptr;
  if (!curves || curves->kind != YamlNode::kSequence) fail(where(curves ? *curves : root), "expected a top-level list 'curves'");
  std::vector<FeatureCurve> out;
  for (const YamlNode& c : curves->items) {
    if (c.kind != YamlNode::kMapping) fail(where(c), "expected each curve to be a mapping");
    FeatureCurve curve;
    curve.line = line_at(text, c.at);
    if (const YamlNode* sharp = c.find("sharp")) {
      if (sharp->kind != YamlNode::kScalar || (sharp->text != "true" && sharp->text != "false"))
        fail(where(*sharp), "expected sharp: true or false, found '", sharp->text, "'");
      curve.sharp = sharp->text == "true";
    }
    if (const YamlNode* idx = c.find("vert_indices")) {
      if (idx->kind != YamlNode::kSequence) fail(where(*idx), "expected vert_indices to be a list");
      for (const YamlNode& v : idx->items) {
        int x = -1;
        const char* end = v.text.data() + v.text.size();
        const auto r = std::from_chars(v.text.data(), end, x);
        if (v.kind != YamlNode::kScalar || r.ec != std::errc() || r.ptr != end || x < 0)
          fail(where(v), "expected a vertex index (an integer >= 0), found '", v.text, "'");
        curve.vert_indices.push_back(x);
      }
    }
    out.push_back(std::move(curve));
  }
  return out;
}

std::vector<FeatureCurve> read_abc_features(const std::string& path) { return parse_abc_features(read_file_bytes(path), path); }

MatrixX2i sharp_curve_segments(const std::vector<FeatureCurve>& curves) {
  std::set<std::pair<int, int>> pairs;
  for (const FeatureCurve& c : curves)
    if (c.sharp)
      for (size_t i = 0; i + 1 < c.vert_indices.size(); ++i)
        if (c.vert_indices[i] != c.vert_indices[i + 1]) pairs.insert(std::minmax(c.vert_indices[i], c.vert_indices[i + 1]));
  MatrixX2i E(Eigen::Index(pairs.size()), 2);
  Eigen::Index row = 0;
  for (const auto& [a, b] : pairs) E.row(row++) << a, b;
  return E;
}

Eigen::Index segments_off_mesh(const MatrixX2i& segments, const MatrixX3i& F) {
  std::set<std::pair<int, int>> sides;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sides.insert(std::minmax(F(f, k), F(f, (k + 1) % 3)));
  Eigen::Index off = 0;
  for (Eigen::Index s = 0; s < segments.rows(); ++s) off += !sides.count(std::minmax(segments(s, 0), segments(s, 1)));
  return off;
}

SharpCurves sharp_curves_in_frame(const MatrixX3d& raw, const MatrixX2i& segments, const Eigen::RowVector3d& centre,
                                  double scale) {
  QLOSS_CHECK(std::isfinite(scale) && scale > 0.0, "sharp_curves_in_frame: expected a scale > 0, got ", scale);
  QLOSS_CHECK(segments.size() == 0 || (segments.minCoeff() >= 0 && segments.maxCoeff() < raw.rows()),
              "sharp_curves_in_frame: the segments name vertices outside the ", raw.rows(), " given");
  std::vector<int> row_of(size_t(raw.rows()), -1);  // raw index -> row of V
  for (Eigen::Index i = 0; i < segments.size(); ++i) row_of[size_t(segments.data()[i])] = 0;
  SharpCurves c;
  c.raw.resize(Eigen::Index(std::count(row_of.begin(), row_of.end(), 0)));
  c.V.resize(c.raw.size(), 3);
  Eigen::Index a = 0;
  for (size_t v = 0; v < row_of.size(); ++v) {
    if (row_of[v] < 0) continue;
    row_of[v] = int(a);
    c.raw(a) = int(v);
    c.V.row(a++) = (raw.row(Eigen::Index(v)) - centre) / scale;
  }
  c.E.resize(segments.rows(), 2);
  for (Eigen::Index s = 0; s < segments.rows(); ++s) c.E.row(s) << row_of[size_t(segments(s, 0))], row_of[size_t(segments(s, 1))];
  return c;
}

}  // namespace qloss
