find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(bap_catch_main OBJECT catch_main.cpp)
target_link_libraries(bap_catch_main PUBLIC Catch2::Catch2)
# Test code is glue around the Release libraries it tests: -O1 compiles it much faster.
target_compile_options(bap_catch_main PRIVATE -O1)

# What each folder's tests link (default: everything, through the runner).
set(BAP_TEST_LIBS_common bap_common)
set(BAP_TEST_LIBS_motion bap_motion)
set(BAP_TEST_LIBS_entropy bap_entropy)
set(BAP_TEST_LIBS_energy bap_energy)
set(BAP_TEST_LIBS_bapindex bap_bapindex)
set(BAP_TEST_LIBS_mpeg4 bap_mpeg4)

# One test binary per folder (tests/motion -> test_motion); adding a .cpp needs no CMake edit.
file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir ${_areas})
  get_filename_component(_area ${_dir} NAME)
  if(NOT IS_DIRECTORY ${_dir} OR _area STREQUAL "fixtures" OR _area STREQUAL "fuzz")
    continue()
  endif()
  file(GLOB _src CONFIGURE_DEPENDS ${_dir}/*.cpp)
  if(NOT _src)
    continue()
  endif()
  add_executable(test_${_area} ${_src} $<TARGET_OBJECTS:bap_catch_main>)
  target_include_directories(test_${_area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(DEFINED BAP_TEST_LIBS_${_area})
    set(_libs ${BAP_TEST_LIBS_${_area}})
  else()
    set(_libs bap_runner)
  endif()
  target_link_libraries(test_${_area} PRIVATE ${_libs} Catch2::Catch2 OpenMP::OpenMP_CXX)
  target_compile_options(test_${_area} PRIVATE -O1)
  list(LENGTH _src _count)
  if(_count GREATER 1)  # catch.hpp once per test binary, not once per file
    target_precompile_headers(test_${_area} PRIVATE <catch2/catch.hpp>)
  endif()
  target_compile_definitions(test_${_area} PRIVATE
    BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}"
    BAPBENCH_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # A test name that ctest cannot pass back to Catch (a ';' splits it) matches no test case and would pass
  # without running: make that a failure.
  catch_discover_tests(test_${_area} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TEST_PREFIX "${_area}: "
                       PROPERTIES FAIL_REGULAR_EXPRESSION "No test cases matched")
endforeach()
