cmake_minimum_required(VERSION 3.20)
project(bapbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BAPBENCH_WERROR "Treat warnings as errors" ON)
option(BAPBENCH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BAPBENCH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(BAPBENCH_TESTS "Build the Catch2 tests" ON)
option(BAPBENCH_MICRO "Build the Google Benchmark micro-benchmarks (bapbench_micro)" ON)

add_compile_options(-Wall -Wextra)
# Every function starts on a 64-byte line, so that code added elsewhere moves a decoder loop by whole lines
# only: at GCC's 16 bytes, a change to the bounded codecs alone shifted BAP-Indexing's loops by 48 bytes
# and its scalar packed decode ran 1.8x slower, its AVX-512 ones 1.12x (docs/results/duet.md, the CI gate).
# scripts/ci-duet gives a base from before this line the same flag.
set(BAPBENCH_CODE_ALIGNMENT -falign-functions=64)
add_compile_options(${BAPBENCH_CODE_ALIGNMENT})

# The target architecture (cmake/toolchain-aarch64.cmake sets CMAKE_SYSTEM_PROCESSOR when cross-compiling):
# the AVX2/AVX-512 sources are built on x86_64 only, the NEON ones on aarch64 only (codecs/common/arch.h).
string(TOLOWER "${CMAKE_SYSTEM_PROCESSOR}" _bap_processor)
if(_bap_processor MATCHES "^(x86_64|amd64)$")
  set(BAPBENCH_ARCH x86_64)
elseif(_bap_processor MATCHES "^(aarch64|arm64)$")
  set(BAPBENCH_ARCH aarch64)
else()
  set(BAPBENCH_ARCH ${_bap_processor})
endif()
message(STATUS "bapbench: target architecture ${BAPBENCH_ARCH}")
if(NOT BAPBENCH_ARCH STREQUAL "x86_64")
  # GCC fuses a*b+c into an FMA wherever the target has one (every aarch64), which x86-64's baseline
  # never does: off, so sizes, QCPs and DEF equal the x86-64 build's (scripts/deterministic-columns).
  # Eigen's NEON pmadd calls vfmaq itself where __ARM_FEATURE_FMA is defined, whatever the flag:
  # undefined, it is vmlaq, a multiply then an add, as SSE2's. Left as it is on x86-64, where its
  # object code and the callgrind baseline stay as they were.
  add_compile_options(-ffp-contract=off)
  if(BAPBENCH_ARCH STREQUAL "aarch64")
    add_compile_options(-U__ARM_FEATURE_FMA)
  endif()
endif()
if(BAPBENCH_WERROR)
  add_compile_options(-Werror)
endif()
if(BAPBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 under -fsanitize reports false maybe-uninitialized inside libstdc++ (std::regex's std::function).
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_library(PFM_LIBRARY NAMES pfm REQUIRED)
find_path(PFM_INCLUDE_DIR perfmon/pfmlib_perf_event.h REQUIRED)

# Everything includes from the repository root: #include "codecs/motion/motion.h".
set(BAPBENCH_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
# Compile flags are recorded in machine.json and profile reports.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(BAPBENCH_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}} ${BAPBENCH_CODE_ALIGNMENT}")

# The commit the binaries are built from, refreshed on every build (cmake/stamp_commit.cmake).
set(BAPBENCH_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(bapbench_commit_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${BAPBENCH_ROOT} -DOUTPUT=${BAPBENCH_GENERATED_DIR}/bapbench_commit.h
          -P ${BAPBENCH_ROOT}/cmake/stamp_commit.cmake
  BYPRODUCTS ${BAPBENCH_GENERATED_DIR}/bapbench_commit.h
  COMMENT "stamping the git commit")

add_subdirectory(base)
add_subdirectory(codecs)
add_subdirectory(energy)
add_subdirectory(reports)
add_subdirectory(bench)

# cmake --install: the binaries to bin/, scripts, energy profiles, the default data and the decode
# baseline to share/bapbench/ (found relative to the binary, or through BAPBENCH_HOME).
install(TARGETS bapbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET bapbench_profile)
  install(TARGETS bapbench_profile RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(PROGRAMS scripts/plot scripts/ci-profile DESTINATION ${CMAKE_INSTALL_DATADIR}/bapbench/scripts)
install(DIRECTORY energy/profiles/ DESTINATION ${CMAKE_INSTALL_DATADIR}/bapbench/energy/profiles)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/bapbench/data)
install(FILES bench/baseline/decode-profile.csv DESTINATION ${CMAKE_INSTALL_DATADIR}/bapbench/bench/baseline)

if(BAPBENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(BAPBENCH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
