# occ view: only this folder touches GLFW and OpenGL.
#   occ_viewer_input  GL-free: input handling, frame scheduling, mini map layout, tour opening,
#                     the edit mode's keys and mouse (edit_input.cpp); tested without a display
#                     (tests/viewer).
#   occ_viewer        the window (viewer.hpp): GLFW lifetime and loop (window.cpp), the GL frame
#                     (gl_frame.cpp), the Dear ImGui HUD (hud.cpp, edit_hud.cpp), the at-rest cast
#                     (rest_job.cpp), --bench (bench.cpp), the tone-mapping display pass and the
#                     GPU renderer (gpu_*.cpp).
# cmd_view.cpp is compiled into occ itself: its static registration would be dropped from a
# static library that nothing references.
find_package(glfw3 3.3 CONFIG REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

add_library(occ_viewer_input STATIC input.cpp minimap.cpp tour_source.cpp edit_input.cpp)
target_include_directories(occ_viewer_input PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(occ_viewer_input PUBLIC occ_tour occ_author PRIVATE occ_io)

# Debian's libimgui.a has the GLFW and OpenGL 3 backends compiled in (headers under backends/).
add_library(occ_viewer STATIC window.cpp gl_frame.cpp hud.cpp edit_hud.cpp rest_job.cpp bench.cpp
            bench_transition.cpp gpu_gl.cpp gpu_display.cpp gpu_renderer.cpp gpu_occ_shader.cpp
            gpu_frame.cpp gpu_atlas.cpp)
target_link_libraries(occ_viewer PUBLIC occ_viewer_input occ_play
                      PRIVATE occ_io glfw OpenGL::GL PkgConfig::IMGUI TBB::tbb ${CMAKE_DL_LIBS})

target_sources(occ PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cmd_view.cpp)
target_link_libraries(occ PRIVATE occ_viewer)
