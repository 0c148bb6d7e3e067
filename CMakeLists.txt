# ARAP-GS: drag-based As-Rigid-As-Possible editing of 3D Gaussian Splatting scenes.
#
# Builds the C++ engine in native/ and the Python extension modules arap_gs._core,
# _image and _refine, which are placed inside the add-on package addon/arap_gs/ so that
# the same folder serves plain Python (PYTHONPATH=addon) and Blender.
cmake_minimum_required(VERSION 3.18)
project(arap_gs VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The module ships in a zip to other machines, so the instruction set is a
# portable baseline rather than -march=native: x86-64-v2 (SSE4.2, POPCNT), what
# official Blender itself needs. ARAPGS_AVX2_ENGINE builds the engine a second time
# for x86-64-v3 (AVX2, FMA, BMI2) as _core_avx2, which arap_gs/engine_choice.py loads
# instead where the CPU has it (docs/platforms.md).
# (A new name: build folders configured before keep ARAPGS_ARCH=x86-64-v3 in their cache.)
set(ARAPGS_BASELINE_ARCH "x86-64-v2" CACHE STRING "Value for -march (empty: compiler default)")
if(ARAPGS_BASELINE_ARCH)
  add_compile_options(-march=${ARAPGS_BASELINE_ARCH})
endif()
option(ARAPGS_AVX2_ENGINE "Also build the engine for x86-64-v3 (AVX2, FMA) as _core_avx2, chosen at import" ON)
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(ARAPGS_WITH_IMAGES "Build image I/O with OpenImageIO" ON)
option(ARAPGS_WITH_TORCH "Build the libtorch refinement module" ON)
option(ARAPGS_BUILD_TESTS "Build the C++ unit tests" ON)
# _core needs nothing but glibc and OpenMP's runtime, which is copied next to it
# (native/CMakeLists.txt, docs/platforms.md). OFF: the system's libgomp is used.
option(ARAPGS_BUNDLE_OPENMP "Copy the compiler's libgomp.so.1 next to the _core module" ON)

# Checking builds, each in a build folder of its own (never the one setup.sh makes):
# ARAPGS_FUZZ builds the libFuzzer harnesses of fuzz/ (clang++; scripts/fuzz.sh);
# ARAPGS_SANITIZE instruments the engine, _core and the C++ tests with the named
# sanitizers, "address,undefined" or "thread" (scripts/sanitize.sh). Both turn any
# undefined behaviour into an abort, so it cannot pass unnoticed, and keep frame
# pointers for the reports' stacks. _core is then an ordinary module (no static C++
# runtime, no version script; native/CMakeLists.txt), loaded with the sanitizer's
# runtime preloaded.
option(ARAPGS_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang++ only)" OFF)
set(ARAPGS_SANITIZE "" CACHE STRING "Sanitizers for the engine and the C++ tests (address,undefined or thread)")
if(ARAPGS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ARAPGS_FUZZ needs clang++ (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
elseif(ARAPGS_SANITIZE)
  add_compile_options(-fsanitize=${ARAPGS_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${ARAPGS_SANITIZE})
endif()

# Where the compiled Python modules go: inside the package, next to __init__.py.
set(ARAPGS_PACKAGE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/addon/arap_gs" CACHE PATH
    "Folder the Python extension modules are written to")

find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

enable_testing()
add_subdirectory(native)
if(ARAPGS_FUZZ)
  add_subdirectory(fuzz)
endif()
