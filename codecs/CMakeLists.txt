# One library per concern; each folder globs its own sources so adding a file needs no CMake edit.
function(bap_library name dir)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/impl/*.cpp)
  if(NOT BAPBENCH_ARCH STREQUAL "x86_64")
    list(FILTER _src EXCLUDE REGEX "_(avx2|avx512)\\.cpp$")
  endif()
  if(NOT BAPBENCH_ARCH STREQUAL "aarch64")
    list(FILTER _src EXCLUDE REGEX "_neon\\.cpp$")
  endif()
  add_library(${name} STATIC ${_src})
  target_include_directories(${name} PUBLIC ${BAPBENCH_ROOT})
endfunction()

# What the codecs share (SIMD helpers, option declarations); project-wide infrastructure is in base/.
bap_library(bap_common common)
target_link_libraries(bap_common PUBLIC bap_base PRIVATE PkgConfig::XXHASH)

bap_library(bap_motion motion)
target_link_libraries(bap_motion PUBLIC bap_common Eigen3::Eigen)

bap_library(bap_entropy entropy)
target_link_libraries(bap_entropy PUBLIC bap_common)

bap_library(bap_bapindex bapindex)
target_link_libraries(bap_bapindex PUBLIC bap_motion PRIVATE OpenMP::OpenMP_CXX PkgConfig::XXHASH)
# The block FK's baseline, AVX2 and AVX-512 builds must round alike: no FMA contraction; sqrt
# without errno so it vectorises.
set_source_files_properties(bapindex/impl/block_fk.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
# The lanes bucketing adds w·d as the scalar pass does, never fused.
set_source_files_properties(bapindex/impl/segment_lists_avx512.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

# Off except to prove the CI timing gate (scripts/ci-duet --self-test): BAP-Indexing's AVX-512 loop does
# BAPBENCH_SLOW_DECODE_STEPS dependent multiplies more per decoded frame (1: about +10 % on bai8 here).
option(BAPBENCH_SLOW_DECODE_FOR_GATE_TEST "slow BAP-Indexing's AVX-512 decoder by fixed work per frame (gate test only)" OFF)
set(BAPBENCH_SLOW_DECODE_STEPS 1 CACHE STRING "multiplies per frame of BAPBENCH_SLOW_DECODE_FOR_GATE_TEST")
if(BAPBENCH_SLOW_DECODE_FOR_GATE_TEST)
  set_source_files_properties(bapindex/impl/decode_avx512.cpp PROPERTIES
                              COMPILE_DEFINITIONS BAPBENCH_SLOW_DECODE_FOR_GATE_TEST=${BAPBENCH_SLOW_DECODE_STEPS})
  message(STATUS "bapbench: BAPBENCH_SLOW_DECODE_FOR_GATE_TEST: BAP-Indexing's AVX-512 decoder is slowed on purpose")
endif()

bap_library(bap_mpeg4 mpeg4)
target_link_libraries(bap_mpeg4 PUBLIC bap_motion bap_entropy PRIVATE PkgConfig::XXHASH)

bap_library(bap_bounded bounded)
target_link_libraries(bap_bounded PUBLIC bap_motion PRIVATE PkgConfig::XXHASH)
bap_library(bap_bounded_pack bounded_pack)
target_link_libraries(bap_bounded_pack PUBLIC bap_bounded PRIVATE PkgConfig::XXHASH)
# The SIMD block decoders convert as the scalar one does: no FMA contraction.
set_source_files_properties(bounded_pack/impl/decode_scalar.cpp bounded_pack/impl/decode_avx2.cpp
                            bounded_pack/impl/decode_avx512.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# The peer codecs, on Debian libraries (scripts/setup installs them).
bap_library(bap_peers peers)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
pkg_check_modules(BROTLI REQUIRED IMPORTED_TARGET libbrotlienc libbrotlidec)
find_package(zfp CONFIG QUIET)
if(NOT zfp_FOUND)
  # Debian's libzfp-dev is not Multi-Arch: same, so a cross build has the target's libzfp1 (the
  # runtime library) and the host's headers, which are the same on every architecture.
  find_path(ZFP_INCLUDE_DIR zfp.h REQUIRED)
  find_library(ZFP_LIBRARY NAMES zfp libzfp.so.1 REQUIRED)
  add_library(zfp::zfp UNKNOWN IMPORTED)
  set_target_properties(zfp::zfp PROPERTIES IMPORTED_LOCATION ${ZFP_LIBRARY} INTERFACE_INCLUDE_DIRECTORIES ${ZFP_INCLUDE_DIR})
  message(STATUS "zfp: no CMake config for this architecture; using ${ZFP_LIBRARY}")
endif()
find_path(HTSCODECS_INCLUDE_DIR htscodecs/rANS_static4x16.h REQUIRED)  # Debian ships no .pc for htscodecs
find_library(HTSCODECS_LIBRARY htscodecs REQUIRED)
target_include_directories(bap_peers PRIVATE ${HTSCODECS_INCLUDE_DIR})
target_link_libraries(bap_peers PUBLIC bap_motion bap_mpeg4
  PRIVATE PkgConfig::ZSTD PkgConfig::LZMA PkgConfig::BROTLI zfp::zfp ${HTSCODECS_LIBRARY})

# The registry ties the codecs together by name.
add_library(bap_codecs STATIC ${CMAKE_CURRENT_SOURCE_DIR}/registry.cpp)
target_include_directories(bap_codecs PUBLIC ${BAPBENCH_ROOT})
target_link_libraries(bap_codecs PUBLIC bap_bapindex bap_mpeg4 bap_bounded bap_bounded_pack bap_peers)
