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

# The study's rules that several codecs share (codecs/study/study.h declares the rows).
bap_library(bap_study study)
target_link_libraries(bap_study PUBLIC bap_motion)

bap_library(bap_bapindex bapindex)
target_link_libraries(bap_bapindex PUBLIC bap_motion bap_study PRIVATE OpenMP::OpenMP_CXX PkgConfig::XXHASH)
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
target_link_libraries(bap_bounded PUBLIC bap_motion bap_study PRIVATE PkgConfig::XXHASH)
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

# The registry (codecs/registry.cpp), in this order: one line per codec, its library and the function
# its entry.cpp defines. A codec built outside codecs/ (BAPBENCH_EXTRA_CODEC_DIRS, e.g. the toy codec
# tests/toy_codec/) calls bap_codec() from its own CMakeLists.txt.
function(bap_codec library entry_function)
  set_property(GLOBAL APPEND PROPERTY BAP_CODEC_LIBRARIES ${library})
  set_property(GLOBAL APPEND PROPERTY BAP_CODEC_ENTRIES ${entry_function})
endfunction()
bap_codec(bap_bapindex bapindex_codec_entry)
bap_codec(bap_mpeg4 mpeg4_codec_entry)
bap_codec(bap_mpeg4 mpeg4_fast_codec_entry)
bap_codec(bap_bounded bounded_rans_codec_entry)
bap_codec(bap_bounded_pack bounded_pack_codec_entry)
bap_codec(bap_peers peers::quant_zstd_codec_entry)
bap_codec(bap_peers peers::quant_xz_codec_entry)
bap_codec(bap_peers peers::quant_rans_codec_entry)
bap_codec(bap_peers peers::quant_brotli_codec_entry)
bap_codec(bap_peers peers::zfp_codec_entry)

set(BAPBENCH_EXTRA_CODEC_DIRS "" CACHE STRING "folders (relative to the source root) of further codecs, each with a CMakeLists.txt that calls bap_codec()")
foreach(_dir ${BAPBENCH_EXTRA_CODEC_DIRS})
  string(MAKE_C_IDENTIFIER "${_dir}" _bin)
  add_subdirectory(${BAPBENCH_ROOT}/${_dir} ${CMAKE_BINARY_DIR}/extra_codecs/${_bin})
endforeach()

get_property(_entries GLOBAL PROPERTY BAP_CODEC_ENTRIES)
get_property(_libraries GLOBAL PROPERTY BAP_CODEC_LIBRARIES)
set(_decls "")
set(_list "")
foreach(_e ${_entries})
  if(_e MATCHES "^(.*)::([^:]+)$")
    string(APPEND _decls "namespace bap::${CMAKE_MATCH_1} { CodecEntry ${CMAKE_MATCH_2}(); }\n")
  else()
    string(APPEND _decls "namespace bap { CodecEntry ${_e}(); }\n")
  endif()
  string(APPEND _list "    ${_e}(),\n")
endforeach()
file(CONFIGURE OUTPUT ${BAPBENCH_GENERATED_DIR}/codec_entries.inc
     CONTENT "// Generated by codecs/CMakeLists.txt from its bap_codec() lines: the registry's entries, in order.\n${_decls}namespace bap {\ninline std::vector<CodecEntry> registered_entries() {\n  return {\n${_list}  };\n}\n}  // namespace bap\n")
list(REMOVE_DUPLICATES _libraries)
add_library(bap_codecs STATIC ${CMAKE_CURRENT_SOURCE_DIR}/registry.cpp)
target_include_directories(bap_codecs PUBLIC ${BAPBENCH_ROOT} PRIVATE ${BAPBENCH_GENERATED_DIR})
target_link_libraries(bap_codecs PUBLIC bap_study ${_libraries})
