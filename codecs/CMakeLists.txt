# One library per concern; each folder globs its own sources so adding a file needs no CMake edit.
function(bap_library name dir)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/impl/*.cpp)
  if(NOT _src)  # a folder still being written: keep the target so dependants configure
    set(_src ${CMAKE_CURRENT_SOURCE_DIR}/common/empty.cpp)
  endif()
  add_library(${name} STATIC ${_src})
  target_include_directories(${name} PUBLIC ${BAPBENCH_ROOT})
endfunction()

bap_library(bap_common common)
target_link_libraries(bap_common PUBLIC fmt::fmt PRIVATE PkgConfig::XXHASH)
# Run-time files (codecs/common/resources.h): an install's share/bapbench relative to its bin/, else the source tree.
file(RELATIVE_PATH _datadir_from_bin "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/bapbench")
target_compile_definitions(bap_common PRIVATE BAPBENCH_DATADIR_FROM_BIN="${_datadir_from_bin}"
                                              BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")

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

bap_library(bap_mpeg4 mpeg4)
target_link_libraries(bap_mpeg4 PUBLIC bap_motion bap_entropy PRIVATE PkgConfig::XXHASH)

bap_library(bap_bounded bounded)
target_link_libraries(bap_bounded PUBLIC bap_motion PRIVATE PkgConfig::XXHASH)
# The peer codecs, on Debian libraries (scripts/setup installs them).
bap_library(bap_peers peers)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
pkg_check_modules(BROTLI REQUIRED IMPORTED_TARGET libbrotlienc libbrotlidec)
find_package(zfp REQUIRED CONFIG)
find_path(HTSCODECS_INCLUDE_DIR htscodecs/rANS_static4x16.h REQUIRED)  # Debian ships no .pc for htscodecs
find_library(HTSCODECS_LIBRARY htscodecs REQUIRED)
target_include_directories(bap_peers PRIVATE ${HTSCODECS_INCLUDE_DIR})
target_link_libraries(bap_peers PUBLIC bap_motion bap_mpeg4
  PRIVATE PkgConfig::ZSTD PkgConfig::LZMA PkgConfig::BROTLI zfp::zfp ${HTSCODECS_LIBRARY})

# The registry ties the codecs together by name.
add_library(bap_codecs STATIC ${CMAKE_CURRENT_SOURCE_DIR}/registry.cpp)
target_include_directories(bap_codecs PUBLIC ${BAPBENCH_ROOT})
target_link_libraries(bap_codecs PUBLIC bap_bapindex bap_mpeg4 bap_bounded bap_peers)
