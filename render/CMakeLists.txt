# Off-screen rendering. Reads world data only; world/ and agents/ never depend on it.
add_library(quadplan_render
  gl_context.cpp
  meshes.cpp
  shader.cpp
  camera.cpp
  scene_renderer.cpp
  box_filter.cpp
  text_overlay.cpp
  png_writer.cpp
  video_writer.cpp)
# OSMesa linked directly and never libGL ahead of it (shared notes, pitfall 2).
find_package(Freetype REQUIRED)  # labels on frames (libfreetype-dev, fonts-dejavu-core)
target_link_libraries(quadplan_render PUBLIC quadplan_world PRIVATE PkgConfig::OSMESA PNG::PNG
  Freetype::Freetype)
target_compile_definitions(quadplan_render PRIVATE GL_GLEXT_PROTOTYPES)
# Bit-exact with the GLSL filter it replaced: no fused multiply-adds (render/box_filter.cpp).
set_source_files_properties(box_filter.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
