// The GLSL programs: Phong-lit meshes (or flat colour for lines), sphere impostors, text, and the
// former 2x2 box filter (the reference of render/box_filter.hpp).
// Mesh vertices come in world space with a colour each (attributes 0 position, 1 normal,
// 2 colour), so a whole frame's solids go in one draw call: llvmpipe's cost per call dominated
// otherwise. Spheres are one camera-facing quad each (instanced: attribute 0 centre and radius,
// 1 colour with alpha), ray-cast per pixel: llvmpipe's cost was in the triangles of meshed spheres.
#pragma once

namespace quadplan::render {

// Both throw std::runtime_error with the GLSL log on failure.
unsigned int build_phong_program();
unsigned int build_sphere_program();
// The 2x2 box filter as llvmpipe ran it until render/box_filter.hpp took its place; no longer
// drawn with, kept as the reference that filter is tested to match bit for bit. Samples texture
// unit 0 (uniform u_source), u_height: the output's rows.
unsigned int build_downsample_program();
// Text from a glyph atlas (render/text_overlay.hpp): uniforms u_atlas, u_size, u_top_first.
unsigned int build_text_program();

}  // namespace quadplan::render
