# The C++ engine: one static library per area, three Python modules on top: arap_gs._core
# (scenes, deformation, rendering, cameras, metrics), arap_gs._image (OpenImageIO) and
# arap_gs._refine (libtorch), so that each heavy dependency loads only where it is used.
# Dependencies point down only: bindings -> areas -> core. Third-party headers
# stay inside the .cpp files of the area that needs them.

function(arapgs_area name)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(arapgs_${name} STATIC ${_sources})
  target_include_directories(arapgs_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(arapgs_${name} PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
endfunction()

# A module that runs on other Linux systems than the one it was built on (the add-on
# zip): the C++ runtime and libgcc linked in; only PyInit_* exported (the version
# script), so a host process's own libstdc++ never binds to the module's copy;
# unused sections dropped (which also drops libstdc++'s std::random_device and its
# arc4random, GLIBC_2.36); glibc 2.38's C23 strtol family defined inside
# (bindings/portable/glibc_c23_strtol.cpp), so a build on Debian 13 still loads on
# glibc 2.35; OpenMP's runtime found next to the module ($ORIGIN), where
# ARAPGS_BUNDLE_OPENMP copies the compiler's libgomp.so.1 (of the builds sharing the
# package folder, the copy needing the oldest glibc is kept). glibc is the only system
# library left (checked by tests/test_portable_core.py; docs/platforms.md).
# glibc 2.28 floor (bindings/portable/glibc_2_28_pins.cpp): every reference to one of
# ARAPGS_GLIBC_PINNED, the static C++ runtime's and unwinder's included, goes to its
# __wrap_ function there, which calls a version every glibc since 2.2.5 has; the
# pthread functions' old versions live in libpthread.so.0 before glibc 2.34, so it
# is NEEDED (an empty stub on newer glibc), and so is libdl.so.2, where the bundled
# libgomp's dlopen is found on old glibc (scripts/glibc_floor.py).
set(ARAPGS_GLIBC_PINNED exp log pow hypot pthread_create pthread_join pthread_once pthread_mutex_trylock
    __pthread_key_create stat fstat fstat64 __libc_single_threaded _dl_find_object)
# Not link-time optimised: LTO drops the .symver pins of its toplevel asm.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/bindings/portable/glibc_2_28_pins.cpp
                            PROPERTIES COMPILE_OPTIONS -fno-lto)
function(arapgs_portable_module target)
  target_sources(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bindings/portable/glibc_c23_strtol.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/bindings/portable/glibc_2_28_pins.cpp)
  set(_wraps)
  foreach(_symbol ${ARAPGS_GLIBC_PINNED})
    list(APPEND _wraps "-Wl,--wrap=${_symbol}")
  endforeach()
  target_link_options(${target} PRIVATE -static-libstdc++ -static-libgcc -Wl,--gc-sections
                      -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/bindings/module_exports.map
                      -Wl,--enable-new-dtags ${_wraps})
  target_link_libraries(${target} PRIVATE "-Wl,--push-state,--no-as-needed" "-l:libpthread.so.0" "-l:libdl.so.2" "-Wl,--pop-state")
  set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/module_exports.map)
  set_target_properties(${target} PROPERTIES BUILD_WITH_INSTALL_RPATH ON INSTALL_RPATH "$ORIGIN")
  if(ARAPGS_BUNDLE_OPENMP)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libgomp.so.1
                    OUTPUT_VARIABLE _gomp OUTPUT_STRIP_TRAILING_WHITESPACE)
    get_filename_component(_gomp "${_gomp}" REALPATH)
    if(NOT EXISTS "${_gomp}")
      message(FATAL_ERROR "libgomp.so.1 of ${CMAKE_CXX_COMPILER} not found (ARAPGS_BUNDLE_OPENMP)")
    endif()
    # Kept only if it asks no newer glibc than a copy another build put there (bundle_library.py).
    add_custom_command(TARGET ${target} POST_BUILD
                       COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/bundle_library.py
                               "${_gomp}" "${ARAPGS_PACKAGE_DIR}"
                       COMMENT "Bundling OpenMP's runtime with ${target}")
    # zlib, for the compressed splat formats (see arapgs_formats below).
    get_filename_component(_zlib "${ZLIB_LIBRARY_RELEASE}" REALPATH)
    if(NOT _zlib)
      get_filename_component(_zlib "${ZLIB_LIBRARY}" REALPATH)
    endif()
    add_custom_command(TARGET ${target} POST_BUILD
                       COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/bundle_library.py
                               "${_zlib}" "${ARAPGS_PACKAGE_DIR}"
                       COMMENT "Bundling zlib with ${target}")
  endif()
endfunction()

arapgs_area(core)
arapgs_area(io)
target_link_libraries(arapgs_io PUBLIC arapgs_core)
# The compressed splat formats (native/formats): zstd, WebP and minizip are linked
# from Debian's static archives (built position-independent), so _core asks nothing
# new of the system (Debian 12's libzstd.a makes one PC-relative reference to a global
# function, ZSTD_copySequencesToSeqStoreExplicitBlockDelim, which a shared object may
# not make to a symbol it exports: _core exports only PyInit__core in every build, so
# that function is local to it and the reference links); Debian's static zlib is not position-independent, so zlib is
# linked as libz.so.1 and bundled next to the module like libgomp (docs/platforms.md).
arapgs_area(formats)
find_library(ARAPGS_ZSTD_STATIC NAMES libzstd.a REQUIRED)
find_library(ARAPGS_WEBP_STATIC NAMES libwebp.a REQUIRED)
find_library(ARAPGS_SHARPYUV_STATIC NAMES libsharpyuv.a)
find_library(ARAPGS_MINIZIP_STATIC NAMES libminizip.a REQUIRED)
find_package(ZLIB REQUIRED)
# SPZ's rotated coordinate systems turn the SH with deform/sh_rotation.
target_link_libraries(arapgs_formats PUBLIC arapgs_io arapgs_core
                      PRIVATE arapgs_deform ${ARAPGS_MINIZIP_STATIC} ${ARAPGS_WEBP_STATIC} ${ARAPGS_ZSTD_STATIC} ZLIB::ZLIB)
# The readers and writers must agree bit for bit with splat-transform (JavaScript rounds
# every multiply and every add): no fused multiply-adds in this area, although the build
# targets x86-64-v3, which has FMA, and GCC fuses across statements by default.
target_compile_options(arapgs_formats PRIVATE -ffp-contract=off)
target_link_libraries(arapgs_formats PRIVATE nlohmann_json::nlohmann_json)
if(ARAPGS_SHARPYUV_STATIC)
  target_link_libraries(arapgs_formats PRIVATE ${ARAPGS_SHARPYUV_STATIC})
endif()
arapgs_area(spatial)
target_link_libraries(arapgs_spatial PUBLIC arapgs_core)
arapgs_area(deform)
target_link_libraries(arapgs_deform PUBLIC arapgs_spatial arapgs_core PRIVATE nlohmann_json::nlohmann_json)
arapgs_area(camera)
target_link_libraries(arapgs_camera PUBLIC arapgs_core PRIVATE nlohmann_json::nlohmann_json)
arapgs_area(metrics)
target_link_libraries(arapgs_metrics PUBLIC arapgs_camera arapgs_core)
# Image I/O is optional: OpenImageIO's CMake config is broken on Debian 12
# without OpenCV headers, so it is found through its pkg-config file.
if(ARAPGS_WITH_IMAGES)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
  arapgs_area(image)
  target_link_libraries(arapgs_image PUBLIC arapgs_core PRIVATE PkgConfig::OpenImageIO)
endif()
arapgs_area(render)
target_link_libraries(arapgs_render PUBLIC arapgs_core)

file(GLOB _binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp)
pybind11_add_module(_core MODULE ${_binding_sources})
target_link_libraries(_core PRIVATE arapgs_deform arapgs_render arapgs_metrics arapgs_camera arapgs_formats arapgs_io arapgs_spatial arapgs_core)
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${ARAPGS_PACKAGE_DIR}"
  LIBRARY_OUTPUT_DIRECTORY_RELEASE "${ARAPGS_PACKAGE_DIR}"
  LIBRARY_OUTPUT_DIRECTORY_DEBUG "${ARAPGS_PACKAGE_DIR}")
# A sanitizer or fuzzing build loads _core next to the sanitizer's runtime, which a
# static C++ runtime and a hidden operator new would bypass: it stays an ordinary module.
if(NOT ARAPGS_SANITIZE AND NOT ARAPGS_FUZZ)
  arapgs_portable_module(_core)
else()
  # Only PyInit__core exported, as in the portable build: see the note on libzstd.a above.
  target_link_options(_core PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/bindings/module_exports.map)
endif()

# The same engine for x86-64-v3 (AVX2, FMA, BMI2): every source of _core's areas
# compiled once more into one module, _core_avx2.<abi>.so, whose init function is
# still PyInit__core (arap_gs/engine_choice.py loads it as arap_gs._core where the
# CPU has x86-64-v3, the baseline _core elsewhere). A separate module rather than
# AVX2 functions inside _core: Eigen picks its vector width when a header is
# compiled, so an AVX2 copy of any kernel inside one module would bring AVX2 copies
# of Eigen's inline templates, which the linker may hand to the baseline code too.
# Two modules keep every AVX2 instruction out of the baseline one (checked by
# tests/test_engine_choice.py).
if(ARAPGS_AVX2_ENGINE)
  set(_avx2_sources ${_binding_sources})
  foreach(_area core io formats spatial deform camera metrics render)
    file(GLOB _area_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_area}/*.cpp)
    list(APPEND _avx2_sources ${_area_sources})
  endforeach()
  pybind11_add_module(_core_avx2 MODULE ${_avx2_sources})
  target_compile_options(_core_avx2 PRIVATE -march=x86-64-v3)
  target_include_directories(_core_avx2 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(_core_avx2 PRIVATE Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
                        ${ARAPGS_MINIZIP_STATIC} ${ARAPGS_WEBP_STATIC} ${ARAPGS_ZSTD_STATIC} ZLIB::ZLIB)
  if(ARAPGS_SHARPYUV_STATIC)
    target_link_libraries(_core_avx2 PRIVATE ${ARAPGS_SHARPYUV_STATIC})
  endif()
  # The formats area's bit-exactness with splat-transform (no fused multiply-adds), as above.
  file(GLOB _formats_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/formats/*.cpp)
  set_source_files_properties(${_formats_sources} PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
  set_target_properties(_core_avx2 PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY "${ARAPGS_PACKAGE_DIR}"
    LIBRARY_OUTPUT_DIRECTORY_RELEASE "${ARAPGS_PACKAGE_DIR}"
    LIBRARY_OUTPUT_DIRECTORY_DEBUG "${ARAPGS_PACKAGE_DIR}")
  if(NOT ARAPGS_SANITIZE AND NOT ARAPGS_FUZZ)
    arapgs_portable_module(_core_avx2)
  else()
    target_link_options(_core_avx2 PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/bindings/module_exports.map)
  endif()
endif()

# arap_gs._cpu_level: whether this CPU (as CPUID reports it, also under an emulator)
# runs x86-64-v3; plain C API, no engine, so that asking never loads an engine.
pybind11_add_module(_cpu_level MODULE ${CMAKE_CURRENT_SOURCE_DIR}/bindings/cpu_level/module_cpu_level.cpp)
target_link_options(_cpu_level PRIVATE -static-libstdc++ -static-libgcc
                    -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/bindings/module_exports.map)
set_target_properties(_cpu_level PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${ARAPGS_PACKAGE_DIR}"
  LIBRARY_OUTPUT_DIRECTORY_RELEASE "${ARAPGS_PACKAGE_DIR}"
  LIBRARY_OUTPUT_DIRECTORY_DEBUG "${ARAPGS_PACKAGE_DIR}")

# Image I/O is a module of its own (arap_gs._image): OpenImageIO's ~260 shared
# libraries would otherwise load with every `import arap_gs._core`.
if(ARAPGS_WITH_IMAGES)
  pybind11_add_module(_image MODULE ${CMAKE_CURRENT_SOURCE_DIR}/bindings/image_module/module_image.cpp)
  target_link_libraries(_image PRIVATE arapgs_image arapgs_core)
  set_target_properties(_image PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY "${ARAPGS_PACKAGE_DIR}"
    LIBRARY_OUTPUT_DIRECTORY_RELEASE "${ARAPGS_PACKAGE_DIR}"
    LIBRARY_OUTPUT_DIRECTORY_DEBUG "${ARAPGS_PACKAGE_DIR}")
endif()

if(ARAPGS_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  file(GLOB _test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  add_executable(arapgs_native_tests ${_test_sources})
  target_link_libraries(arapgs_native_tests PRIVATE arapgs_deform arapgs_render arapgs_io arapgs_spatial arapgs_core
                        GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(arapgs_native_tests)
endif()

# The refinement stage (libtorch) is a separate module, arap_gs._refine, so that
# the deformation path builds and imports without libtorch.
if(ARAPGS_WITH_TORCH)
  find_package(Torch CONFIG QUIET)
  if(Torch_FOUND)
    arapgs_area(refine)
    # The image priors (ESRGAN with its layers-model reader, TorchScript, external command, the factory)
    # live in refine/priors/ and build into the same library.
    file(GLOB _prior_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/refine/priors/*.cpp)
    target_sources(arapgs_refine PRIVATE ${_prior_sources})
    target_link_libraries(arapgs_refine PUBLIC arapgs_render arapgs_core ${TORCH_LIBRARIES} PRIVATE nlohmann_json::nlohmann_json)
    if(ARAPGS_WITH_IMAGES)  # the command prior exchanges images with its program as files
      target_link_libraries(arapgs_refine PRIVATE arapgs_image)
      target_compile_definitions(arapgs_refine PRIVATE ARAPGS_WITH_IMAGES=1)
    else()
      target_compile_definitions(arapgs_refine PRIVATE ARAPGS_WITH_IMAGES=0)
    endif()
    file(GLOB _refine_binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/refine/bindings/*.cpp)
    pybind11_add_module(_refine MODULE ${_refine_binding_sources})
    target_link_libraries(_refine PRIVATE arapgs_refine arapgs_core)
    set_target_properties(_refine PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY "${ARAPGS_PACKAGE_DIR}"
      LIBRARY_OUTPUT_DIRECTORY_RELEASE "${ARAPGS_PACKAGE_DIR}"
      LIBRARY_OUTPUT_DIRECTORY_DEBUG "${ARAPGS_PACKAGE_DIR}")
  else()
    message(WARNING "libtorch not found (Debian: libtorch-dev): arap_gs._refine (appearance refinement) is not built")
  endif()
endif()
