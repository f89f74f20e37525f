# qloss_report: `qloss report`'s page (a run or an experiment folder as one self-contained HTML
# file). viewer.js and report.css are embedded at build time into report_assets.h (embed_text.cmake).
set(report_assets_h ${CMAKE_CURRENT_BINARY_DIR}/generated/tools/report/report_assets.h)
add_custom_command(
  OUTPUT ${report_assets_h}
  COMMAND ${CMAKE_COMMAND} "-DOUT=${report_assets_h}"
          "-DFILES=kReportCss=${CMAKE_CURRENT_SOURCE_DIR}/report.css\;kViewerJs=${CMAKE_CURRENT_SOURCE_DIR}/viewer.js"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS report.css viewer.js embed_text.cmake
  COMMENT "Embedding the report's viewer.js and report.css")
add_library(qloss_report STATIC
  html_text.cpp
  geometry_blob.cpp
  svg_curves.cpp
  shape_view.cpp
  report_page.cpp
  run_report.cpp
  experiment_report.cpp
  ${report_assets_h}
)
target_include_directories(qloss_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(qloss_report PUBLIC qloss_train qloss_render)
