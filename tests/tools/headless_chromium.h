// headless_chromium.h: a page opened in Debian's chromium without a screen, for the tests of what
// a person would see (tests/tools/test_report.cpp).
//
// find_chromium(): $QLOSS_CHROMIUM, else `chromium` or `chromium-browser` on the PATH, else "" (the
// test then skips: tools/install_deps.sh installs chromium for tools/test.sh and CI).
// dump_dom(page): the DOM of page#selftest (viewer.js then runs its self-test) after its scripts ran (`chromium --headless --dump-dom`), with
// --no-sandbox (CI runs as root, where Chromium's sandbox refuses to start) and WebGL on the
// SwiftShader software renderer (--use-angle=swiftshader --enable-unsafe-swiftshader: there is no
// GPU), /tmp instead of /dev/shm (small in containers), in a profile folder of its own. The page's
// scripts run before its load event, after which Chromium dumps the DOM. pre_text(dom, id): the text of <pre id="ID" ...>, unescaped.
#pragma once
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "tests/fault_env.h"
#include "tests/test_util.h"

namespace qloss::test {

inline std::string find_chromium() {
  const char* env = std::getenv("QLOSS_CHROMIUM");
  if (env && *env) return env;
  const Ran r = run_shell("command -v chromium || command -v chromium-browser");
  if (r.code != 0) return "";
  std::string path = r.output.substr(0, r.output.find('\n'));
  return path;
}

// "file://" + the absolute path, every byte but unreserved ones and '/' percent-encoded.
inline std::string file_url(const std::string& path) {
  std::string url = "file://";
  for (unsigned char c : std::filesystem::absolute(path).string()) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
      url += char(c);
    } else {
      char b[4];
      std::snprintf(b, sizeof b, "%%%02X", c);
      url += b;
    }
  }
  return url;
}

inline Ran dump_dom(const std::string& chromium, const std::string& page) {
  const std::string profile = temp_dir("chromium_profile");
  return run_shell("timeout 300 " + shell_quoted(chromium) +
                   " --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader --disable-dev-shm-usage"
                   " --no-first-run --user-data-dir=" + shell_quoted(profile) + " --dump-dom " + shell_quoted(file_url(page) + "#selftest") + " 2>/dev/null");
}

inline std::string pre_text(const std::string& dom, const std::string& id) {
  const size_t open = dom.find("<pre id=\"" + id + "\"");
  if (open == std::string::npos) return "<missing>";
  const size_t start = dom.find('>', open) + 1, end = dom.find("</pre>", start);
  std::string text, raw = dom.substr(start, end - start);
  for (size_t i = 0; i < raw.size(); ++i) {
    const std::pair<const char*, char> refs[] = {{"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&#39;", '\''}, {"&amp;", '&'}};
    bool replaced = false;
    for (const auto& [ref, c] : refs)
      if (raw.compare(i, std::strlen(ref), ref) == 0) {
        text += c;
        i += std::strlen(ref) - 1;
        replaced = true;
        break;
      }
    if (!replaced) text += raw[i];
  }
  return text;
}

}  // namespace qloss::test
