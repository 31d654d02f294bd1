# One static library per module; dependencies run one way (docs/architecture.md):
#   io, diag                      the base: files and images; diagnostics, YAML checks, names,
#                                 numbers
#   geometry <- maps <- scene, render <- tour <- play, author
# A module links PUBLIC the modules and libraries its headers expose and PRIVATE what only its
# .cpp files use, and declares every third-party library it includes: only io includes
# OpenImageIO (in its image module, below), only io and maps OpenEXR and Imath.
function(occ_module name)
  cmake_parse_arguments(M "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX "/io/oiio/")  # the image module is a library of its own
  add_library(occ_${name} STATIC ${srcs})
  target_include_directories(occ_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(occ_${name} PUBLIC ${M_PUBLIC} PRIVATE ${M_PRIVATE})
endfunction()

# io writes PNG (libpng) and reads and writes RGB(A) OpenEXR itself; every other image goes
# through the image module, a shared library holding OpenImageIO that io loads with dlopen on
# first use (engine/io/image_module.hpp): linking OpenImageIO into occ cost 0.4 s and 130 MiB at
# every start. The module is written beside occ (build/libocc_image_oiio.so), where io looks
# first; its build path is compiled in as the second place (the test executables in build/tests/).
find_package(PNG REQUIRED)
occ_module(io PRIVATE OpenEXR::OpenEXR Imath::Imath PNG::PNG ${CMAKE_DL_LIBS})
add_library(occ_image_oiio MODULE io/oiio/image_oiio.cpp)
target_include_directories(occ_image_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_image_oiio PRIVATE OpenImageIO::OpenImageIO)
set_target_properties(occ_image_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
set_property(SOURCE io/image_module.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             OCC_IMAGE_MODULE_PATH="$<TARGET_FILE:occ_image_oiio>")
add_dependencies(occ_io occ_image_oiio)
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
