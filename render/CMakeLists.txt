# Off-screen rendering. Reads world data only; world/ and agents/ never depend on it.
add_library(quadplan_render
  gl_context.cpp
  meshes.cpp
  shader.cpp
  camera.cpp
  scene_renderer.cpp
  png_writer.cpp
  video_writer.cpp)
# OSMesa linked directly and never libGL ahead of it (shared notes, pitfall 2).
target_link_libraries(quadplan_render PUBLIC quadplan_world PRIVATE PkgConfig::OSMESA PNG::PNG)
target_compile_definitions(quadplan_render PRIVATE GL_GLEXT_PROTOTYPES)
