find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(bap_catch_main OBJECT catch_main.cpp)
target_link_libraries(bap_catch_main PUBLIC Catch2::Catch2)
# Test code is glue around the Release libraries it tests: -O1 compiles it much faster.
target_compile_options(bap_catch_main PRIVATE -O1)

# What each folder's tests link (default: everything, through the runner).
set(BAP_TEST_LIBS_base bap_base)
set(BAP_TEST_LIBS_common bap_common)
set(BAP_TEST_LIBS_motion bap_motion)
set(BAP_TEST_LIBS_entropy bap_entropy)
set(BAP_TEST_LIBS_energy bap_energy)
set(BAP_TEST_LIBS_bapindex bap_codecs)  # container_checksum: the registry picks a stream's trailer
set(BAP_TEST_LIBS_mpeg4 bap_mpeg4)
set(BAP_TEST_LIBS_bounded_pack bap_codecs)

# One test binary per folder (tests/motion -> test_motion); adding a .cpp needs no CMake edit.
file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir ${_areas})
  get_filename_component(_area ${_dir} NAME)
  if(NOT IS_DIRECTORY ${_dir} OR _area STREQUAL "fixtures" OR _area STREQUAL "fuzz")
    continue()
  endif()
  file(GLOB _src CONFIGURE_DEPENDS ${_dir}/*.cpp)
  # The NEON paths' tests exist where the NEON paths do: aarch64 builds (build-arm64 runs them
  # under qemu). Elsewhere they are not registered, and configuring says so.
  if(NOT BAPBENCH_ARCH STREQUAL "aarch64")
    set(_neon ${_src})
    list(FILTER _neon INCLUDE REGEX "neon[^/]*\\.cpp$")
    list(FILTER _src EXCLUDE REGEX "neon[^/]*\\.cpp$")
    foreach(_f ${_neon})
      file(RELATIVE_PATH _rel ${BAPBENCH_ROOT} ${_f})
      message(STATUS "bapbench: ${_rel} not built: the NEON decoders exist in aarch64 builds only (this one: ${BAPBENCH_ARCH})")
    endforeach()
  endif()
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
  # The areas that run whole sharded or repeated `tables` jobs are the long tests (label long): README
  # command 2 leaves them out, .ci/run runs them.
  set(_labels "")
  if(_area STREQUAL "cluster" OR _area STREQUAL "harness")
    set(_labels LABELS long)
  endif()
  catch_discover_tests(test_${_area} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TEST_PREFIX "${_area}: "
                       PROPERTIES FAIL_REGULAR_EXPRESSION "No test cases matched" ${_labels})
endforeach()

# Behaviour kept through refactoring: the deterministic output of the main job and the frontier.
add_test(NAME "harness: tables and frontier keep their deterministic columns (sizes, QCPs, grids, DEF)"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deterministic_output.sh $<TARGET_FILE:bapbench> ${BAPBENCH_ROOT}
                 ${CMAKE_CURRENT_BINARY_DIR}/deterministic_output)
set_tests_properties("harness: tables and frontier keep their deterministic columns (sizes, QCPs, grids, DEF)"
                     PROPERTIES LABELS long)

# A codec is its folder and one row: a second tree with the toy codec of tests/fixtures/toy_codec/, in
# build-toy/ beside build/ (at the same depth, so that ccache's base_dir finds build/'s objects).
add_test(NAME "registry: a toy codec from its folder alone is in codecs --json, the frontier, Table 2, the fuzz targets and the profile"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/toy_codec_test.sh ${BAPBENCH_ROOT} ${BAPBENCH_ROOT}/build-toy)
set_tests_properties("registry: a toy codec from its folder alone is in codecs --json, the frontier, Table 2, the fuzz targets and the profile"
                     PROPERTIES LABELS long TIMEOUT 1500)

# bapbench report's page in a real browser (label `browser`; run by .ci/run).
include(${CMAKE_CURRENT_SOURCE_DIR}/report/browser.cmake)

# Corpus totals over ../shared/data/corpus (tests/corpus/corpus_totals.sh): the frontier in shards with
# scripts/corpus, merged, and corpus.csv recomputed from the merged per-trial rows by check_totals.py.
# Three short trials (16_49 LF, 127_08 CRLF, 49_05 with a CRLF ASF) in the default suite; twelve trials of
# four subjects under label corpus (`ctest -L corpus`), labelled long too so that README command 2
# (`-LE long`) leaves it out, and kept out of .ci/run (its long step runs `-L long -LE corpus`).
add_test(NAME "corpus: totals of a sharded frontier over 3 corpus trials (one CRLF) agree with its per-trial rows"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corpus/corpus_totals.sh $<TARGET_FILE:bapbench> ${BAPBENCH_ROOT}
                 ${CMAKE_CURRENT_BINARY_DIR}/corpus_totals_3 2 16_49,127_08,49_05
                 --codecs mpeg4-fast:step=1,4,16,64,bounded-rans:max-error=0.01,0.1,1,zfp:tolerance=1,16
                 --min-time 0 --min-reps 1)
add_test(NAME "corpus: totals over folders split by codec equal one run's; a codec in two folders is refused, or replaced with --replace"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corpus/totals_split.sh $<TARGET_FILE:bapbench> ${BAPBENCH_ROOT}
                 ${CMAKE_CURRENT_BINARY_DIR}/totals_split)
add_test(NAME "corpus: the sharded frontier over 12 trials of 4 subjects, corpus grid: totals agree with the per-trial rows"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corpus/corpus_totals.sh $<TARGET_FILE:bapbench> ${BAPBENCH_ROOT}
                 ${CMAKE_CURRENT_BINARY_DIR}/corpus_totals_12 2
                 16_49,16_48,16_50,127_08,127_07,127_14,49_05,49_04,49_07,07_10,07_09,07_11 --min-time 0.005)
set_tests_properties("corpus: the sharded frontier over 12 trials of 4 subjects, corpus grid: totals agree with the per-trial rows"
                     PROPERTIES LABELS "corpus;long" TIMEOUT 1800)
