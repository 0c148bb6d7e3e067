# libFuzzer harnesses of the readers that take files from strangers (scripts/fuzz.sh
# builds and runs them). Configured only with -DARAPGS_FUZZ=ON and clang++: the
# top-level CMakeLists.txt then compiles the whole engine with
# -fsanitize=fuzzer-no-link,address,undefined (coverage feedback and the sanitizers
# inside the readers), and each harness here links libFuzzer's main on top.
set(_native ${PROJECT_SOURCE_DIR}/native)

function(arapgs_fuzzer name)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all ${name})
endfunction()

add_custom_target(fuzz_all)

arapgs_fuzzer(fuzz_ply_header)
target_link_libraries(fuzz_ply_header PRIVATE arapgs_io)
arapgs_fuzzer(fuzz_ply)
target_link_libraries(fuzz_ply PRIVATE arapgs_io)
arapgs_fuzzer(fuzz_scene_file)
target_link_libraries(fuzz_scene_file PRIVATE arapgs_formats arapgs_io)
arapgs_fuzzer(fuzz_sog_files)
target_link_libraries(fuzz_sog_files PRIVATE arapgs_formats arapgs_io)
arapgs_fuzzer(fuzz_gltf_files)
target_link_libraries(fuzz_gltf_files PRIVATE arapgs_formats arapgs_io)
arapgs_fuzzer(fuzz_recipe)
target_link_libraries(fuzz_recipe PRIVATE arapgs_deform)
arapgs_fuzzer(fuzz_track)
target_link_libraries(fuzz_track PRIVATE arapgs_deform)
arapgs_fuzzer(fuzz_colmap_text)
target_link_libraries(fuzz_colmap_text PRIVATE arapgs_camera)
arapgs_fuzzer(fuzz_colmap_binary)
target_link_libraries(fuzz_colmap_binary PRIVATE arapgs_camera)
arapgs_fuzzer(fuzz_camera_json)
target_link_libraries(fuzz_camera_json PRIVATE arapgs_camera)
# The ESRGAN prior's model reader lives in the libtorch area (native/refine) but
# needs no libtorch itself, so its one source file is compiled in here alone.
arapgs_fuzzer(fuzz_keras_model ${_native}/refine/priors/keras_model.cpp)
target_link_libraries(fuzz_keras_model PRIVATE arapgs_core nlohmann_json::nlohmann_json)
# The Real-ESRGAN prior's ncnn reader: likewise one source file, no libtorch.
arapgs_fuzzer(fuzz_ncnn_model ${_native}/refine/priors/ncnn_model.cpp)
target_link_libraries(fuzz_ncnn_model PRIVATE arapgs_core)
