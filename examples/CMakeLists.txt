# Programs that use an installed logpsm through find_package, as another project would:
#   cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH=<logpsm's install prefix>
#   cmake --build build/examples
# docs/api.md walks through both.
cmake_minimum_required(VERSION 3.25)
project(logpsm_examples LANGUAGES CXX)

find_package(logpsm 0.1 CONFIG REQUIRED)

# The hardware model alone: logpsm::hw needs only TBB and nlohmann-json.
add_executable(rasterize_triangles rasterize_triangles/main.cpp)
target_link_libraries(rasterize_triangles PRIVATE logpsm::hw)

# A glTF scene against ray-traced truth: the whole library (absent from an install of the
# hardware model alone, LOGPSM_LIBRARY=OFF).
if(TARGET logpsm::logpsm)
  add_executable(render_gltf render_gltf/main.cpp)
  target_link_libraries(render_gltf PRIVATE logpsm::logpsm)
endif()
