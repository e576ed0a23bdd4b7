cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's VTK/HDF5 config files need MPI::MPI_C.
project(rbcflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RBCFLOW_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(RBCFLOW_TESTS "Build the test suite" ON)
option(RBCFLOW_GUI "Build the interactive window, rbcflow gui (GLFW, Dear ImGui)" ON)
option(RBCFLOW_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RBCFLOW_FUZZ "Build only the solver and its libFuzzer targets (clang; tests/fuzz)" OFF)

# Every dependency is a Debian 12 package; nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
# Open MPI spreads a sweep's runs over ranks and machines (app/studies/sweep_mpi.cpp); optional.
find_package(MPI COMPONENTS C)
# Rendering and VTK output (render/): Debian's VTK 9.1 is built for X only, so off-screen frames
# come from an EGL context of our own, or from VTK's X window on an X display such as Xvfb
# (render/offscreen*.cpp).
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOImage RenderingOpenGL2
  RenderingCore ChartsCore ViewsContext2D RenderingContextOpenGL2 RenderingFreeType
  InteractionStyle RenderingAnnotation)
find_package(OpenGL REQUIRED COMPONENTS EGL GLX)
find_package(X11 REQUIRED)
# The interactive window (app/interactive/gui/): GLFW for the window, Debian's static Dear ImGui with its
# GLFW and OpenGL 3 back ends. Without them, rbcflow gui says how to get it.
if(RBCFLOW_GUI)
  find_package(glfw3 3.3 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL)
endif()

# A switch over an enum must name every value (the GUI script verbs rely on it).
add_compile_options(-Wall -Wextra -Werror=switch)
# sqrt without errno handling vectorises (7x faster pair loops); the solver never reads errno.
# Without -fno-trapping-math GCC may not compute a root or a division in a lane whose result a
# select then drops, unless the target can mask it: with AVX-512 the pair loops vectorise, for
# AVX2 (RBCFLOW_NATIVE=OFF, -march=x86-64-v3) they stayed scalar. The solver never reads the
# floating-point exception flags.
add_compile_options(-fno-math-errno -fno-trapping-math)
if(RBCFLOW_NATIVE)
  add_compile_options(-march=native)
endif()

# Sanitizers: every error stops the program (UBSan would only print otherwise).
if(RBCFLOW_SANITIZE OR RBCFLOW_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RBCFLOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RBCFLOW_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_subdirectory(solver)
  add_subdirectory(app/studies)  # the study-file parser alone (rbcflow_study_file)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(solver)
add_subdirectory(render)
add_subdirectory(app)
add_subdirectory(bench)

if(RBCFLOW_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
