# One static library per module; dependencies run one way (docs/architecture.md):
#   io, diag                      the base: files and images; diagnostics, YAML checks, names,
#                                 numbers
#   geometry <- maps <- scene, render <- tour <- play, author
# A module links PUBLIC the modules and libraries its headers expose and PRIVATE what only its
# .cpp files use, and declares every third-party library it includes: only io includes
# OpenImageIO, only maps OpenEXR and Imath.
function(occ_module name)
  cmake_parse_arguments(M "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(occ_${name} STATIC ${srcs})
  target_include_directories(occ_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(occ_${name} PUBLIC ${M_PUBLIC} PRIVATE ${M_PRIVATE})
endfunction()

occ_module(io PRIVATE OpenImageIO::OpenImageIO)
occ_module(diag PUBLIC yaml-cpp)
occ_module(geometry PUBLIC glm::glm)
occ_module(maps PUBLIC occ_geometry occ_io
                PRIVATE occ_diag OpenEXR::OpenEXR Imath::Imath TBB::tbb)
occ_module(scene PUBLIC occ_maps occ_diag PRIVATE yaml-cpp TBB::tbb)
occ_module(render PUBLIC occ_maps PRIVATE occ_io occ_diag TBB::tbb Threads::Threads)
occ_module(tour PUBLIC occ_render occ_diag PRIVATE yaml-cpp TBB::tbb Threads::Threads)
occ_module(play PUBLIC occ_tour PRIVATE occ_io occ_diag yaml-cpp)
occ_module(author PUBLIC occ_tour occ_diag PRIVATE occ_io yaml-cpp TBB::tbb)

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
  # Sanitizer builds leave the hot loop's translation unit uninstrumented: its hundreds of
  # template instances took 23 minutes to compile under ASan + UBSan at -O1 on this machine
  # (59 s without), too long for CI. Everything it calls outside that file is instrumented; its
  # output is checked against the flat path by the render tests as in every build.
  if(OCC_SANITIZE)
    set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/render/raycaster.cpp APPEND PROPERTY
                 COMPILE_OPTIONS "-fno-sanitize=address,undefined")
  endif()
endif()
