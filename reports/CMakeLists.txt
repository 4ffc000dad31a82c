file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/impl/*.cpp)
if(_src)
  add_library(bap_reports STATIC ${_src})
else()
  add_library(bap_reports INTERFACE)
endif()
target_include_directories(bap_reports INTERFACE ${BAPBENCH_ROOT})
if(_src)
  target_include_directories(bap_reports PUBLIC ${BAPBENCH_ROOT})
  target_link_libraries(bap_reports PUBLIC bap_base bap_energy nlohmann_json::nlohmann_json)
endif()

# The report page's JS and CSS (reports/report_page.{js,css}), embedded at build time in a generated
# header that report_html.cpp includes.
set(_page_assets ${CMAKE_CURRENT_SOURCE_DIR}/report_page.js ${CMAKE_CURRENT_SOURCE_DIR}/report_page.css)
set(_page_header ${BAPBENCH_GENERATED_DIR}/report_page_assets.h)
add_custom_command(OUTPUT ${_page_header}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_page_header}
          "-DINPUTS=kReportPageJs=${CMAKE_CURRENT_SOURCE_DIR}/report_page.js\;kReportPageCss=${CMAKE_CURRENT_SOURCE_DIR}/report_page.css"
          -P ${BAPBENCH_ROOT}/cmake/embed_text.cmake
  DEPENDS ${_page_assets} ${BAPBENCH_ROOT}/cmake/embed_text.cmake
  COMMENT "embedding the report page's JS and CSS")
target_sources(bap_reports PRIVATE ${_page_header})
target_include_directories(bap_reports PRIVATE ${BAPBENCH_GENERATED_DIR})
