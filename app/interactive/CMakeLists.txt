# The interactive window's testable parts: the stepping worker, the edit model, the script
# reader and the view renderer. Only gui/ sees GLFW and ImGui.
add_library(rbcflow_interactive STATIC sim_worker.cpp gui_model.cpp gui_script.cpp view_renderer.cpp)
target_include_directories(rbcflow_interactive PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rbcflow_interactive PUBLIC rbcflow_run Threads::Threads)

if(RBCFLOW_GUI)
  add_library(rbcflow_gui STATIC gui/gui_window.cpp gui/panel.cpp)
  target_link_libraries(rbcflow_gui PUBLIC rbcflow_interactive PRIVATE glfw PkgConfig::IMGUI
    OpenGL::GL ${CMAKE_DL_LIBS})
endif()
