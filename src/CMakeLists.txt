# The occ command: main.cpp plus one file per subcommand (cmd_*.cpp), each registering itself.
file(GLOB cmd_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.cpp)
add_executable(occ main.cpp ${cmd_srcs})
target_link_libraries(occ PRIVATE occ_play occ_scene occ_author CLI11::CLI11)
set_target_properties(occ PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(OCC_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()
