# results library: tables (Markdown, LaTeX, CSV, HTML), SVG plots and static HTML reports
# regenerated from records.
add_library(mjbench_results
  plots.cc
  report.cc
  tables.cc)
target_include_directories(mjbench_results PUBLIC ${PROJECT_SOURCE_DIR})
mjbench_use_precompiled_headers(mjbench_results LIBRARY)
target_compile_definitions(mjbench_results PRIVATE MJBENCH_RESULTS_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(mjbench_results PUBLIC mjbench_benchmark nlohmann_json::nlohmann_json)
