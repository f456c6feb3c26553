#include "report_html.h"

#include "report_data.h"
#include "sonarmap/io/atomic_file.h"

namespace sonarmap::report {

extern "C" {
extern const unsigned char sonarmap_report_bundle[];
extern const unsigned long sonarmap_report_bundle_size;
}

std::string_view pageScript() {
  return {reinterpret_cast<const char*>(sonarmap_report_bundle), sonarmap_report_bundle_size};
}

namespace {

constexpr const char* kStyle = R"CSS(
body { font-family: system-ui, sans-serif; margin: 0 auto; max-width: 1200px; padding: 0 16px 48px; color: #1d2a33; }
h1 { margin-top: 24px; } h2 { border-bottom: 1px solid #ccd; padding-bottom: 4px; margin-top: 32px; }
table { border-collapse: collapse; margin: 8px 0; } th, td { text-align: left; padding: 3px 12px 3px 0; }
th { font-weight: 600; color: #456; } .images { display: flex; flex-wrap: wrap; gap: 12px; }
figure { margin: 0; } figure img { max-width: 380px; max-height: 380px; image-rendering: pixelated; border: 1px solid #ccd; }
figcaption { font-size: 12px; color: #456; max-width: 380px; } .swatch { padding: 1px 6px; margin: 0 4px; border: 1px solid #999; }
#view3d { width: 100%; min-height: 560px; } pre { background: #f4f6f8; padding: 8px; max-height: 360px; overflow: auto; }
)CSS";

std::string escapeScriptData(const std::string& json) {
  std::string out;
  out.reserve(json.size());
  for (std::size_t i = 0; i < json.size(); ++i) {
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += json[i];
    }
  }
  return out;
}

}  // namespace

std::string renderReportHtml(const nlohmann::json& data) {
  const std::string_view script = pageScript();
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  html += data.value("title", std::string("sonarmap report"));
  html += "</title>\n<style>";
  html += kStyle;
  html += "</style>\n</head>\n<body>\n<div id=\"report\"></div>\n<script id=\"sonarmap-data\" type=\"application/json\">";
  html += escapeScriptData(data.dump());
  html += "</script>\n";
  if (script.empty()) {
    html += "<p><strong>This sonarmap was built without the report's page script (npm packages missing); "
            "run scripts/setup.sh and rebuild.</strong></p>\n";
  } else {
    html += "<script>";
    html += script;
    html += "</script>\n";
  }
  html += "</body>\n</html>\n";
  return html;
}

std::string writeReport(const ReportOptions& options) {
  const std::string out = options.output.empty() ? options.run_dir + "/report.html" : options.output;
  const std::string html = renderReportHtml(gatherReportData(options));
  io::writeFileAtomically(out, [&](std::ostream& o) { o << html; });
  return out;
}

}  // namespace sonarmap::report
