# One static library per module; dependencies run one way (docs/style):
# geometry <- maps <- scene, render <- tour <- play.
function(occ_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(srcs)
    add_library(occ_${name} STATIC ${srcs})
    target_include_directories(occ_${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(occ_${name} PUBLIC ${M_DEPS})
  else()  # a module without sources yet
    add_library(occ_${name} INTERFACE)
    target_include_directories(occ_${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(occ_${name} INTERFACE ${M_DEPS})
  endif()
endfunction()

occ_module(geometry DEPS glm::glm)
occ_module(maps DEPS occ_geometry OpenEXR::OpenEXR Imath::Imath OpenImageIO::OpenImageIO TBB::tbb)
occ_module(scene DEPS occ_maps yaml-cpp TBB::tbb)
occ_module(render DEPS occ_maps TBB::tbb Threads::Threads)
occ_module(tour DEPS occ_render yaml-cpp)
occ_module(play DEPS occ_tour yaml-cpp)
