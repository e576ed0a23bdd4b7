add_executable(rbcflow main.cpp)
target_link_libraries(rbcflow PRIVATE rbcflow_solver CLI11::CLI11)
