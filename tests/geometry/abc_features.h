// abc_features.h: the sharp-feature annotations of ABC (Koch et al., CVPR 2019), read for tests.
//
// An ABC features file (`*_features_NNN.yml`, and NH-Rep's `*.yml`) is YAML whose top-level
// mapping has a list `curves`; each curve is a mapping with, among others, `sharp: true|false`
// and `vert_indices: [i, j, ...]` (0-based indices into the matching OBJ's vertices, in order
// along the curve). The files come in both YAML styles: block (`curves:` then `- key: value`
// lines) and flow (`{curves: [{key: value, ...}, ...]}` wrapped over lines).
//
// parse_yaml reads just the YAML those files use: block mappings and sequences by indentation
// (a sequence may sit at its key's indentation), flow `[...]` / `{...}` across lines, plain and
// quoted scalars, `#` comments and `---`. Anything else — block scalars (`|`, `>`), anchors
// used as structure, tabs as indentation, wrapped plain scalars, unclosed brackets, nesting
// deeper than 200 — throws qloss::Error with the line, never crashes. Scalars are kept as text.
#pragma once
#include <charconv>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/file_bytes.h"

namespace qloss::test {

struct YamlNode {
  enum Kind { kScalar, kSequence, kMapping } kind = kScalar;
  std::string text;              // a scalar's text (empty for a missing value)
  std::vector<std::string> keys; // a mapping's keys
  std::vector<YamlNode> items;   // a sequence's items, or a mapping's values (one per key)

  const YamlNode* find(const std::string& key) const {
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] == key) return &items[i];
    return nullptr;
  }
};

class YamlParser {
 public:
  explicit YamlParser(const std::string& text, std::string name) : s_(text), name_(std::move(name)) {}

  YamlNode parse() {
    YamlNode root = block(0, 0);
    skip_blank();
    if (i_ < s_.size()) error("expected the end of the document, found more at lower indentation");
    return root;
  }

 private:
  const std::string& s_;
  std::string name_;
  size_t i_ = 0;

  [[noreturn]] void error(const std::string& what) const {
    int line = 1;
    for (size_t k = 0; k < i_ && k < s_.size(); ++k) line += s_[k] == '\n';
    fail(name_, ":", line, ": ", what);
  }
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

  std::string quoted() {
    const char q = peek();
    std::string out;
    for (++i_;; ++i_) {
      if (at_end()) error(std::string("unterminated ") + q + "-quoted string");
      if (q == '"' && peek() == '\\' && i_ + 1 < s_.size()) {
        out += s_[++i_];
      } else if (q == '\'' && peek() == '\'' && peek(1) == '\'') {
        out += s_[++i_];
      } else if (peek() == q) {
        ++i_;
        return out;
      } else {
        out += peek();
      }
    }
  }
  // A plain scalar up to the end of the line, a ": " (when `key`), or (in flow) one of ,[]{}.
  std::string plain(bool flow, bool key) {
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
    return s_.substr(start, end - start);
  }
  YamlNode scalar(std::string text) {
    YamlNode n;
    n.text = std::move(text);
    return n;
  }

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
    if (at_end() || column() < min_col) return {};
    const size_t col = column();
    if (peek() == '[' || peek() == '{') return flow(depth + 1);
    if (peek() == '"' || peek() == '\'') {
      if (!key_ahead()) return scalar(quoted());
    }
    if (sequence_dash()) return block_sequence(col, depth + 1);
    if (key_ahead()) return block_mapping(col, depth + 1);
    return scalar(plain(false, false));
  }

  YamlNode block_sequence(size_t col, int depth) {
    YamlNode n;
    n.kind = YamlNode::kSequence;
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
    YamlNode n;
    n.kind = YamlNode::kMapping;
    for (;;) {
      skip_blank();
      if (at_end() || column() < col) break;
      if (column() > col) error("unexpected indentation in a mapping");
      if (sequence_dash()) break;
      std::string key = (peek() == '"' || peek() == '\'') ? quoted() : plain(false, true);
      if (peek() != ':') error("expected ':' after the key '" + key + "'");
      ++i_;
      skip_inline();
      YamlNode value;
      if (at_end() || peek() == '\n') {  // the value is on the next lines: deeper, or a sequence here
        skip_blank();
        if (!at_end() && (column() > col || (column() == col && sequence_dash())))
          value = column() > col ? block(col + 1, depth) : block_sequence(col, depth + 1);
      } else {  // on this line, and nothing after it
        value = peek() == '[' || peek() == '{' ? flow(depth + 1)
                : peek() == '"' || peek() == '\'' ? scalar(quoted())
                                                 : scalar(plain(false, false));
        skip_inline();
        if (!at_end() && peek() != '\n') error("expected the end of the line after the value of '" + key + "'");
      }
      n.keys.push_back(std::move(key));
      n.items.push_back(std::move(value));
    }
    return n;
  }

  YamlNode flow_node(int depth) {
    skip_blank();
    if (peek() == '[' || peek() == '{') return flow(depth + 1);
    if (peek() == '"' || peek() == '\'') return scalar(quoted());
    return scalar(plain(true, false));
  }

  YamlNode flow(int depth) {
    enter(depth);
    const char close = peek() == '[' ? ']' : '}';
    YamlNode n;
    n.kind = close == ']' ? YamlNode::kSequence : YamlNode::kMapping;
    ++i_;
    for (;;) {
      skip_blank();
      if (at_end()) error(std::string("expected '") + close + "' before the end of the file");
      if (peek() == close) {
        ++i_;
        return n;
      }
      if (n.kind == YamlNode::kMapping) {
        skip_blank();
        n.keys.push_back((peek() == '"' || peek() == '\'') ? quoted() : plain(true, true));
        skip_blank();
        if (peek() != ':') error("expected ':' after the key '" + n.keys.back() + "'");
        ++i_;
      }
      n.items.push_back(flow_node(depth));
      skip_blank();
      if (peek() == ',') {
        ++i_;
      } else if (peek() != close) {
        error(std::string("expected ',' or '") + close + "'");
      }
    }
  }
};

inline YamlNode parse_yaml(const std::string& text, const std::string& name) { return YamlParser(text, name).parse(); }

// One annotated curve of an ABC features file.
struct FeatureCurve {
  bool sharp = false;
  std::vector<int> vert_indices;
};

// The `curves` of a parsed features file; curves without vert_indices are kept with none.
// Throws unless the top level is a mapping with a list `curves` of mappings whose sharp is
// true / false and whose vert_indices are non-negative integers.
inline std::vector<FeatureCurve> feature_curves(const YamlNode& root, const std::string& name) {
  const YamlNode* curves = root.kind == YamlNode::kMapping ? root.find("curves") : nullptr;
  if (!curves || curves->kind != YamlNode::kSequence) fail(name, ": expected a top-level list 'curves'");
  std::vector<FeatureCurve> out;
  for (const YamlNode& c : curves->items) {
    if (c.kind != YamlNode::kMapping) fail(name, ": expected each curve to be a mapping");
    FeatureCurve curve;
    if (const YamlNode* sharp = c.find("sharp")) {
      if (sharp->text != "true" && sharp->text != "false")
        fail(name, ": expected sharp: true or false, found '", sharp->text, "'");
      curve.sharp = sharp->text == "true";
    }
    if (const YamlNode* idx = c.find("vert_indices")) {
      if (idx->kind != YamlNode::kSequence) fail(name, ": expected vert_indices to be a list");
      for (const YamlNode& v : idx->items) {
        int x = -1;
        const char* end = v.text.data() + v.text.size();
        const auto r = std::from_chars(v.text.data(), end, x);
        if (v.kind != YamlNode::kScalar || r.ec != std::errc() || r.ptr != end || x < 0)
          fail(name, ": expected vertex indices, found '", v.text, "'");
        curve.vert_indices.push_back(x);
      }
    }
    out.push_back(std::move(curve));
  }
  return out;
}

inline std::vector<FeatureCurve> read_feature_curves(const std::string& path) {
  return feature_curves(parse_yaml(read_file_bytes(path), path), path);
}

}  // namespace qloss::test
