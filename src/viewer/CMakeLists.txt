# occ view: only this folder touches GLFW and OpenGL (filled by the viewer issue).
