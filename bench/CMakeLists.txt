# The runner is where codecs and meters meet.
file(GLOB _runner CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runner/*.cpp)
if(_runner)
  add_library(bap_runner STATIC ${_runner})
  target_include_directories(bap_runner PUBLIC ${BAPBENCH_ROOT})
  target_link_libraries(bap_runner PUBLIC bap_codecs bap_energy bap_reports PRIVATE OpenMP::OpenMP_CXX)
else()
  add_library(bap_runner INTERFACE)
  target_link_libraries(bap_runner INTERFACE bap_codecs bap_energy bap_reports)
endif()

# One CLI; every bench/cli/cmd_*.cpp registers one subcommand.
file(GLOB _cli CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(bapbench ${_cli})
target_link_libraries(bapbench PRIVATE bap_runner CLI11::CLI11 OpenMP::OpenMP_CXX)
# The CLI is glue (the measured code lives in the libraries): -O1 halves the time spent compiling
# header-only CLI11 in every subcommand.
target_compile_options(bapbench PRIVATE -O1)
# The headers every subcommand parses (CLI11 alone is most of each file's compile time): once a build.
target_precompile_headers(bapbench PRIVATE <CLI/CLI.hpp> <fmt/format.h> <nlohmann/json.hpp> <Eigen/Core>)
add_dependencies(bapbench bapbench_commit_stamp)
target_include_directories(bapbench PRIVATE ${BAPBENCH_GENERATED_DIR})
target_compile_definitions(bapbench PRIVATE
  BAPBENCH_VERSION="${PROJECT_VERSION}"
  BAPBENCH_CXX_FLAGS="${BAPBENCH_CXX_FLAGS}"
  BAPBENCH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")

file(GLOB _micro CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/micro/*.cpp)
if(_micro AND BAPBENCH_MICRO)
  add_executable(bapbench_micro ${_micro})
  target_link_libraries(bapbench_micro PRIVATE bap_runner benchmark::benchmark OpenMP::OpenMP_CXX htscodecs)
  target_compile_definitions(bapbench_micro PRIVATE BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")
endif()

file(GLOB _profile CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/profile/*.cpp)
if(_profile)
  add_executable(bapbench_profile ${_profile})
  target_link_libraries(bapbench_profile PRIVATE bap_codecs bap_energy bap_reports)
  target_compile_definitions(bapbench_profile PRIVATE BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")
endif()
