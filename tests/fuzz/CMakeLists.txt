# libFuzzer targets (-DBAPBENCH_FUZZ=ON, clang). scripts/fuzz configures build-fuzz/ with
# CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined so every library is instrumented;
# each target here adds libFuzzer's main. Entry points: harness.h (shared with tests/robustness).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BAPBENCH_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ or use scripts/fuzz")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  # Instrument the code under test even when configured by hand.
  foreach(_lib bap_base bap_common bap_motion bap_entropy bap_bapindex bap_mpeg4 bap_study bap_bounded bap_bounded_pack bap_peers bap_codecs bap_energy bap_reports)
    target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  endforeach()
endif()

# One binary for every target (the input formats and every registered codec, tests/fuzz/harness.h):
# BAPBENCH_FUZZ_TARGET=<name> picks one, BAPBENCH_FUZZ_LIST=1 lists them (scripts/fuzz does both).
add_executable(fuzz_bapbench ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_main.cpp)
target_include_directories(fuzz_bapbench PRIVATE ${BAPBENCH_ROOT})
target_link_libraries(fuzz_bapbench PRIVATE bap_codecs bap_reports)
target_compile_definitions(fuzz_bapbench PRIVATE BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")
target_compile_options(fuzz_bapbench PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_bapbench PRIVATE -fsanitize=fuzzer,address,undefined)
add_custom_target(fuzz_all DEPENDS fuzz_bapbench)

# Writes the encoder-output seeds (tests/fuzz/corpus/<codec>/) from the clips in data/.
add_executable(fuzz_make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${BAPBENCH_ROOT})
target_link_libraries(fuzz_make_seeds PRIVATE bap_codecs)
target_compile_definitions(fuzz_make_seeds PRIVATE BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")
target_compile_options(fuzz_make_seeds PRIVATE -fsanitize=address,undefined)
target_link_options(fuzz_make_seeds PRIVATE -fsanitize=address,undefined)
