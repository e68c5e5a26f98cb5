// HTML of the report page: escaping, base64 for the figures' data: URIs, a
// small builder that escapes every text it is given, and the page written
// atomically.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rodflow::jobrunner {

// Text for HTML element content and quoted attribute values: & < > " '
// escaped; control bytes other than tab, newline and carriage return shown
// as \xNN (they are not allowed in HTML).
std::string html_escape(std::string_view text);

// RFC 4648 base64 (standard alphabet, '=' padding).
std::string base64_encode(std::string_view bytes);

// Small HTML builders; every text goes through html_escape.
class Html {
 public:
  Html& raw(std::string_view s) {
    out_ += s;
    return *this;
  }
  Html& text(std::string_view s) {
    out_ += html_escape(s);
    return *this;
  }
  Html& element(std::string_view tag, std::string_view content, std::string_view attrs = "") {
    out_ += "<" + std::string(tag) + (attrs.empty() ? "" : " ") + std::string(attrs) + ">";
    text(content);
    out_ += "</" + std::string(tag) + ">";
    return *this;
  }
  // A table with a header row and text cells.
  Html& table(std::string_view id, const std::vector<std::string>& header,
              const std::vector<std::vector<std::string>>& rows) {
    raw("<div class=\"scroll\"><table id=\"").text(id).raw("\"><thead><tr>");
    for (const auto& h : header) element("th", h);
    raw("</tr></thead><tbody>\n");
    for (const auto& r : rows) {
      raw("<tr>");
      for (const auto& c : r) element("td", c);
      raw("</tr>\n");
    }
    return raw("</tbody></table></div>\n");
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

// Writes `text` to a temporary file beside `out`, then renames it over
// `out`: readers see the old page or the new one, never a part; a failure
// leaves no temporary file behind. Throws std::runtime_error naming the file.
void write_page_atomically(const std::string& out, const std::string& text);

}  // namespace rodflow::jobrunner
