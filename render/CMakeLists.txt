# The render library: FrameSnapshots to VTK polydata, .vtp/.pvd series, off-screen frames and plots.
add_library(rbcflow_render
  polydata.cpp
  vtp_series.cpp
  offscreen.cpp
  offscreen_glx.cpp
  frame_renderer.cpp
  plots.cpp
)
target_include_directories(rbcflow_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbcflow_render PUBLIC rbcflow_solver ${VTK_LIBRARIES} OpenGL::EGL OpenGL::GLX
  X11::X11)
vtk_module_autoinit(TARGETS rbcflow_render MODULES ${VTK_LIBRARIES})
