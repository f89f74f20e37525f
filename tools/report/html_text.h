// html_text.h: text made safe for the one HTML page `qloss report` writes, and the two encodings
// it embeds data in.
//
// escape_html: & < > " ' as character references, so any name or path is text in an element or a
// quoted attribute, never markup. json_for_script: JSON text (core/io/json.h's to_json) with every
// < > & and U+2028 / U+2029 written as \uXXXX escapes, so the text inside
// <script type="application/json"> can hold no "</script>" nor "<!--" whatever its strings hold,
// and JSON.parse reads the same value. base64: RFC 4648 with padding, as the browser's atob reads.
// markdown_to_html: the subset of Markdown qloss writes (eval.md, table1.md): "#" headings, pipe
// tables with a |---| separator line, paragraphs of other lines, `code`; everything escaped.
#pragma once
#include <string>
#include <string_view>

namespace qloss {

std::string escape_html(std::string_view text);
std::string json_for_script(std::string_view json);
std::string base64(std::string_view bytes);
std::string markdown_to_html(std::string_view markdown);

}  // namespace qloss
