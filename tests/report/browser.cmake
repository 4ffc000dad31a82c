# bapbench report's page in headless chromium (tests/report/*.test.mjs, playwright-core from
# tests/report/node_modules, both installed by scripts/setup). Label `browser`; they skip (exit 77)
# unless BAPBENCH_BROWSER_TESTS=1, so the README's test command stays quick and .ci/run runs them:
#   BAPBENCH_BROWSER_TESTS=1 ctest --test-dir build -L browser --output-on-failure
set(_report_dir ${CMAKE_CURRENT_SOURCE_DIR}/report)
set(_report_fixture ${CMAKE_CURRENT_BINARY_DIR}/report_fixture)
add_test(NAME "report: browser: fixture runs (tables on jog, and on the default clips)"
         COMMAND ${_report_dir}/make_fixture.sh $<TARGET_FILE:bapbench> ${_report_fixture})
set_tests_properties("report: browser: fixture runs (tables on jog, and on the default clips)" PROPERTIES
  FIXTURES_SETUP report_browser LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 900 RESOURCE_LOCK report_browser)
foreach(_case
    "page|the default run's page: offline, points per chart, hover, toggles, at error E, provenance, size and time"
    "machines|three runs from two machines: both CPUs, compare verdicts"
    "commits|five commits with one step: the change point at that commit only"
    "scale|twenty runs: size and open time")
  string(FIND "${_case}" "|" _bar)
  string(SUBSTRING "${_case}" 0 ${_bar} _file)
  math(EXPR _from "${_bar} + 1")
  string(SUBSTRING "${_case}" ${_from} -1 _what)
  add_test(NAME "report: browser: ${_what}" COMMAND node ${_report_dir}/${_file}.test.mjs)
  set_tests_properties("report: browser: ${_what}" PROPERTIES
    FIXTURES_REQUIRED report_browser LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK report_browser
    ENVIRONMENT "BAPBENCH=$<TARGET_FILE:bapbench>;REPORT_FIXTURE=${_report_fixture};REPORT_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/report_browser/${_file}")
endforeach()
