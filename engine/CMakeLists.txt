# One static library per module; dependencies run one way (docs/architecture.md):
# geometry <- maps <- scene, render <- tour <- play, author.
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

occ_module(io DEPS OpenImageIO::OpenImageIO)
occ_module(diag DEPS yaml-cpp)
occ_module(geometry DEPS glm::glm)
occ_module(maps DEPS occ_geometry occ_io occ_diag OpenEXR::OpenEXR Imath::Imath OpenImageIO::OpenImageIO TBB::tbb)
occ_module(scene DEPS occ_maps yaml-cpp TBB::tbb)
occ_module(render DEPS occ_maps TBB::tbb Threads::Threads)
occ_module(tour DEPS occ_render yaml-cpp)
occ_module(play DEPS occ_tour yaml-cpp)
occ_module(author DEPS occ_tour yaml-cpp)

# The ray caster's hot loop is vectorised with xsimd; AVX2 + FMA when this machine runs them
# (the target CPU is the one CI runs on), otherwise xsimd's SSE baseline.
if(TARGET occ_render)
  # Header-only: its CMake target drags in a link to xtl, which is not installed.
  find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
  target_include_directories(occ_render PRIVATE ${XSIMD_INCLUDE_DIR})
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma")
  check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\") ? 0 : 1; }" OCC_HAVE_AVX2)
  unset(CMAKE_REQUIRED_FLAGS)
  if(OCC_HAVE_AVX2)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/render/raycaster.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  endif()
endif()
