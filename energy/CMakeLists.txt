file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/impl/*.cpp)
add_library(bap_energy STATIC ${_src})
target_include_directories(bap_energy PUBLIC ${BAPBENCH_ROOT} PRIVATE ${PFM_INCLUDE_DIR})
# energy/ knows nothing of motion or codecs: it depends on bap_base only.
target_link_libraries(bap_energy PUBLIC bap_base nlohmann_json::nlohmann_json PRIVATE ${PFM_LIBRARY} Threads::Threads)
# Model parameter files (energy/profiles/<kind>/<name>.json) are found through base/resources.h.
