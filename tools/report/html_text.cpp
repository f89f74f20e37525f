// html_text.cpp: HTML escaping, JSON inside <script>, base64 and qloss's Markdown (html_text.h).
#include "tools/report/html_text.h"

#include <sstream>
#include <vector>

namespace qloss {

std::string escape_html(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string json_for_script(std::string_view json) {
  std::string out;
  out.reserve(json.size());
  for (size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    // U+2028 and U+2029 are E2 80 A8 / E2 80 A9 in UTF-8.
    if (c == '\xE2' && i + 2 < json.size() && json[i + 1] == '\x80' && (json[i + 2] == '\xA8' || json[i + 2] == '\xA9')) {
      out += json[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";
      i += 2;
    } else if (c == '<') {
      out += "\\u003c";
    } else if (c == '>') {
      out += "\\u003e";
    } else if (c == '&') {
      out += "\\u0026";
    } else {
      out += c;
    }
  }
  return out;
}

std::string base64(std::string_view bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t v = 0;
    for (size_t k = 0; k < 3; ++k) v = v << 8 | (k < n ? uint8_t(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? kDigits[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

// `code` spans of already escaped text.
static std::string inline_html(std::string_view line) {
  const std::string e = escape_html(line);
  std::string out;
  bool open = false;
  for (char c : e) {
    if (c == '`') {
      out += open ? "</code>" : "<code>";
      open = !open;
    } else {
      out += c;
    }
  }
  if (open) out += "</code>";
  return out;
}

static std::vector<std::string> table_cells(std::string_view line) {
  std::vector<std::string> cells;
  std::string cell;
  for (size_t i = 1; i < line.size(); ++i) {  // line[0] is the opening '|'
    if (line[i] == '|') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  for (std::string& c : cells) {
    const size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    c = a == std::string::npos ? "" : c.substr(a, b - a + 1);
  }
  return cells;
}

std::string markdown_to_html(std::string_view markdown) {
  std::istringstream in{std::string(markdown)};
  std::ostringstream out;
  std::string line, paragraph;
  bool in_table = false, header_row = false;
  auto end_paragraph = [&] {
    if (!paragraph.empty()) out << "<p>" << paragraph << "</p>\n";
    paragraph.clear();
  };
  auto end_table = [&] {
    if (in_table) out << "</table>\n";
    in_table = false;
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '|') {
      end_paragraph();
      if (line.rfind("|---", 0) == 0 || line.rfind("|:--", 0) == 0) continue;  // the separator line
      if (!in_table) {
        out << "<table>\n";
        in_table = header_row = true;
      }
      const char* tag = header_row ? "th" : "td";
      out << "<tr>";
      for (const std::string& c : table_cells(line)) out << "<" << tag << ">" << inline_html(c) << "</" << tag << ">";
      out << "</tr>\n";
      header_row = false;
      continue;
    }
    end_table();
    if (line.empty()) {
      end_paragraph();
    } else if (line[0] == '#') {
      end_paragraph();
      const size_t level = std::min<size_t>(line.find_first_not_of('#'), 6);
      const size_t start = line.find_first_not_of(' ', level);
      const int h = int(level) + 1;  // the page's own title is the only <h1>
      out << "<h" << std::min(h, 6) << ">" << inline_html(start == std::string::npos ? "" : line.substr(start)) << "</h"
          << std::min(h, 6) << ">\n";
    } else {
      if (!paragraph.empty()) paragraph += ' ';
      paragraph += inline_html(line);
    }
  }
  end_table();
  end_paragraph();
  return out.str();
}

}  // namespace qloss
