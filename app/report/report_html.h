#pragma once
// report.html: one static file holding the page's script (three.js and the viewer, bundled from
// web/ by esbuild when the project is built and compiled into the binary), its style and the data.
// It opens from disk and fetches nothing.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace sonarmap::report {

// The bundled page script; empty when the build had no npm packages (see web/README.md).
std::string_view pageScript();

// The whole page. The data is embedded as JSON inside a <script type="application/json">, with "</"
// escaped so no value can end the element.
std::string renderReportHtml(const nlohmann::json& data);

// Gathers, renders and writes atomically. Returns the path written.
struct ReportOptions;
std::string writeReport(const ReportOptions& options);

}  // namespace sonarmap::report
