# The bottom of the house (as zstd's lib/common/): errors, atomic files, spawning, run-time resources,
# checksums, byte reading, the stream header and the decode-traffic record. Everything else may
# include it; it includes nothing of the project.
file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bap_base STATIC ${_src})
target_include_directories(bap_base PUBLIC ${BAPBENCH_ROOT})
target_link_libraries(bap_base PUBLIC fmt::fmt PRIVATE PkgConfig::XXHASH)
# Run-time files (base/resources.h): an install's share/bapbench relative to its bin/, else the source tree.
file(RELATIVE_PATH _datadir_from_bin "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/bapbench")
target_compile_definitions(bap_base PRIVATE BAPBENCH_DATADIR_FROM_BIN="${_datadir_from_bin}"
                                            BAPBENCH_SOURCE_DIR="${BAPBENCH_ROOT}")
