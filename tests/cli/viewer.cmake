# occ view (docs/viewer.md): the GL-free input tests, and the window end to end under Xvfb.
if(NOT TARGET occ_viewer_input)
  return()
endif()

file(GLOB viewer_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*_test.cpp)
add_executable(occ_test_viewer ${viewer_test_srcs})
target_link_libraries(occ_test_viewer PRIVATE occ_viewer_input GTest::gtest GTest::gtest_main)
target_compile_definitions(occ_test_viewer PRIVATE OCC_TEST_TMP="${OCC_TEST_TMP}")
occ_add_gtests(occ_test_viewer viewer)

# End to end under Xvfb (tests/viewer/xvfb_test.sh), after the demo maps (the fixture of
# tests/cli/play.cmake). Skipped (77) when xvfb-run is missing.
add_executable(occ_viewer_png_compare ${CMAKE_CURRENT_SOURCE_DIR}/viewer/png_compare.cpp)
target_link_libraries(occ_viewer_png_compare PRIVATE OpenImageIO::OpenImageIO)
set(_view_sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer/xvfb_test.sh)
foreach(mode script hud edit)
  add_test(NAME view.xvfb_${mode}
           COMMAND sh ${_view_sh} ${mode} $<TARGET_FILE:occ> $<TARGET_FILE:occ_viewer_png_compare>
                   ${OCC_TEST_TMP}/view-${mode}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(view.xvfb_${mode} PROPERTIES FIXTURES_REQUIRED "play_maps;occ_binary"
                       LABELS viewer SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()
add_test(NAME view.no_display COMMAND sh ${_view_sh} nodisplay $<TARGET_FILE:occ>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(view.no_display PROPERTIES FIXTURES_REQUIRED "play_maps;occ_binary"
                     LABELS viewer TIMEOUT 60)

# The GPU code in a real OpenGL context under Xvfb (tests/viewer/gpu_gl_check.cpp: the display
# pass's tone map, the GPU renderer against the CPU caster) and the two renderers' --no-hud
# screenshots against each other (tests/viewer/gpu_xvfb.sh). Skipped (77) without xvfb-run.
add_executable(occ_test_viewer_gl ${CMAKE_CURRENT_SOURCE_DIR}/viewer/gpu_gl_check.cpp)
target_link_libraries(occ_test_viewer_gl PRIVATE occ_viewer GTest::gtest GTest::gtest_main)
set(_gpu_sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer/gpu_xvfb.sh)
add_test(NAME view.gpu_gl COMMAND sh ${_gpu_sh} gl $<TARGET_FILE:occ_test_viewer_gl>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(view.gpu_gl PROPERTIES LABELS viewer SKIP_RETURN_CODE 77 TIMEOUT 300)
add_test(NAME view.gpu_screenshots
         COMMAND sh ${_gpu_sh} screenshots $<TARGET_FILE:occ> $<TARGET_FILE:occ_viewer_png_compare>
                 ${OCC_TEST_TMP}/view-gpu)
set_tests_properties(view.gpu_screenshots PROPERTIES FIXTURES_REQUIRED "play_maps;occ_binary"
                     LABELS viewer SKIP_RETURN_CODE 77 TIMEOUT 600)
set_property(TEST view.gpu_screenshots PROPERTY WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
