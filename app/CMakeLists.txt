# The report (report.html): C++ gathers the data; the page script (three.js + viewer, web/src) is
# bundled by esbuild from web/node_modules (installed by scripts/setup.sh) and compiled into the
# binary, so a report never needs files beside the executable nor the network.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(SONARMAP_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
file(GLOB web_sources CONFIGURE_DEPENDS ${SONARMAP_WEB_DIR}/src/*.js)
set(report_bundle "")
if(EXISTS ${SONARMAP_WEB_DIR}/node_modules/.bin/esbuild AND EXISTS ${SONARMAP_WEB_DIR}/node_modules/three)
  set(report_bundle ${CMAKE_CURRENT_BINARY_DIR}/report.bundle.js)
  add_custom_command(OUTPUT ${report_bundle}
    COMMAND ${SONARMAP_WEB_DIR}/node_modules/.bin/esbuild src/report.js --bundle --minify --format=iife
            --target=es2020 --log-level=warning --outfile=${report_bundle}
    DEPENDS ${web_sources} WORKING_DIRECTORY ${SONARMAP_WEB_DIR}
    COMMENT "Bundling the report page script (three.js) with esbuild")
  set(SONARMAP_REPORT_HAS_VIEWER ON PARENT_SCOPE)
else()
  message(STATUS "sonarmap: web/node_modules missing (run scripts/setup.sh): report.html gets no page script")
  set(SONARMAP_REPORT_HAS_VIEWER OFF PARENT_SCOPE)
endif()
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_bundle.cpp
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/cmake/embed_bytes.py sonarmap_report_bundle
          ${CMAKE_CURRENT_BINARY_DIR}/report_bundle.cpp ${report_bundle}
  DEPENDS ${report_bundle} ${PROJECT_SOURCE_DIR}/cmake/embed_bytes.py)

file(GLOB report_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/*.cpp)
add_library(sonarmap_report STATIC ${report_sources} ${CMAKE_CURRENT_BINARY_DIR}/report_bundle.cpp)
target_include_directories(sonarmap_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/report)
target_link_libraries(sonarmap_report PUBLIC sonarmap::sonarmap PRIVATE PNG::PNG)
sonarmap_target_defaults(sonarmap_report)

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(sonarmap_cli ${cli_sources})
set_target_properties(sonarmap_cli PROPERTIES OUTPUT_NAME sonarmap RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# OpenVDB first among the program's libraries: Debian builds it BIND_NOW with ~69 k of the ~105 k
# symbol relocations the program's start-up resolves, most of them its own vtables and type
# infos, and the loader looks every symbol up library by library in load order. First in that
# order (after the program) its own symbols are found at once rather than after ~20 other
# libraries (docs/performance.md §11). One linker flag, so that CMake neither moves nor merges it
# with the later OpenVDB::openvdb; --no-as-needed keeps it a direct dependency although the program
# calls OpenVDB only through libsonarmap_io.
target_link_libraries(sonarmap_cli PRIVATE
                      "-Wl,--push-state,--no-as-needed,$<TARGET_LINKER_FILE:OpenVDB::openvdb>,--pop-state"
                      sonarmap::sonarmap sonarmap_report CLI11::CLI11)
sonarmap_target_defaults(sonarmap_cli)
