# libFuzzer targets, one per loader that reads files from other people (docs/robustness.md).
# Configure with clang: CC=clang CXX=clang++ cmake -B build-fuzz -DOCC_FUZZ=ON -DOCC_SANITIZE=ON
# (tools/fuzz does it). Every target feeds its input to one loader and accepts only the loader's
# documented error; any other exception, a crash, a leak or UB is a finding.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OCC_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake ...")
endif()

# Coverage instrumentation for the engine code the fuzzers reach (the engine libraries link into
# the fuzz targets, so their edges must be visible to libFuzzer too).
foreach(lib occ_io occ_diag occ_geometry occ_maps occ_scene occ_render occ_tour occ_play)
  get_target_property(_type ${lib} TYPE)
  if(_type STREQUAL "STATIC_LIBRARY")
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endforeach()

function(occ_fuzz_target name lib)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${lib})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  list(APPEND OCC_FUZZ_TARGETS fuzz_${name})
  set(OCC_FUZZ_TARGETS ${OCC_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

set(OCC_FUZZ_TARGETS)
occ_fuzz_target(tour occ_tour)
occ_fuzz_target(scene occ_scene)
occ_fuzz_target(map occ_maps)
# The playback-script loader (engine/play) arrives separately; fuzz it once its header exists.
if(EXISTS ${PROJECT_SOURCE_DIR}/engine/play/script.hpp)
  occ_fuzz_target(script occ_play)
endif()
add_custom_target(fuzz_all DEPENDS ${OCC_FUZZ_TARGETS})
