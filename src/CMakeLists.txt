# The occ command: main.cpp plus one file per subcommand (cmd_*.cpp), each registering itself.
file(GLOB cmd_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.cpp)
add_executable(occ main.cpp ${cmd_srcs})
# src/ may use every engine module; the third-party libraries it includes itself are declared.
target_link_libraries(occ PRIVATE occ_io occ_diag occ_play occ_scene occ_author CLI11::CLI11 TBB::tbb)
set_target_properties(occ PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(OCC_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()
