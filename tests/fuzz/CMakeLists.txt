# libFuzzer targets (-DBAPBENCH_FUZZ=ON, clang). scripts/fuzz configures build-fuzz/ with
# CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined so every library is instrumented;
# each target here adds libFuzzer's main. Entry points: harness.h (shared with tests/robustness).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BAPBENCH_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ or use scripts/fuzz")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  # Instrument the code under test even when configured by hand.
  foreach(_lib bap_base bap_common bap_motion bap_entropy bap_bapindex bap_mpeg4 bap_bounded bap_bounded_pack bap_peers bap_codecs bap_energy bap_reports)
    target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  endforeach()
endif()

set(BAP_FUZZ_TARGETS asf amc bvh csv bapindex mpeg4 mpeg4-fast bounded-rans bounded-pack quant-zstd quant-xz quant-rans quant-brotli zfp)
add_custom_target(fuzz_all)
foreach(_t ${BAP_FUZZ_TARGETS})
  string(REPLACE "-" "_" _exe "fuzz_${_t}")
  add_executable(${_exe} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_main.cpp)
  target_include_directories(${_exe} PRIVATE ${BAPBENCH_ROOT})
  target_link_libraries(${_exe} PRIVATE bap_codecs bap_reports)
  target_compile_definitions(${_exe} PRIVATE BAPBENCH_FUZZ_TARGET="${_t}" BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")
  target_compile_options(${_exe} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(${_exe} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(fuzz_all ${_exe})
endforeach()

# Writes the encoder-output seeds (tests/fuzz/corpus/<codec>/) from the clips in data/.
add_executable(fuzz_make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${BAPBENCH_ROOT})
target_link_libraries(fuzz_make_seeds PRIVATE bap_codecs)
target_compile_definitions(fuzz_make_seeds PRIVATE BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")
target_compile_options(fuzz_make_seeds PRIVATE -fsanitize=address,undefined)
target_link_options(fuzz_make_seeds PRIVATE -fsanitize=address,undefined)
