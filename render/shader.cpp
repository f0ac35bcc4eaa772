#include "render/shader.hpp"

#include <GL/gl.h>
#include <GL/glext.h>

#include <stdexcept>
#include <string>

namespace quadplan::render {
namespace {

// Shared by both fragment shaders. The light comes from above and to the side of the camera, so
// the projected centre of a sphere keeps the object's own colour. Orthographic views look along
// u_forward everywhere.
const char* const kLighting = R"(
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform int u_ortho;
uniform vec3 u_light_dir;
vec3 view_dir(vec3 p) { return u_ortho == 1 ? u_forward : normalize(p - u_eye); }
vec3 phong(vec3 color, vec3 n, vec3 dir) {
  vec3 l = normalize(u_light_dir);
  float diffuse = max(dot(n, l), 0.0);
  float specular = diffuse > 0.0 ? pow(max(dot(n, normalize(l - dir)), 0.0), 32.0) : 0.0;
  return min(color * (0.3 + 0.7 * diffuse) + vec3(0.3) * specular, vec3(1.0));
}
)";

const char* const kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
uniform mat4 u_view_projection;
out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;
void main() {
  v_world = a_position;
  v_normal = a_normal;
  v_color = a_color;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
)";

const char* const kMeshFragment = R"(
in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;
uniform int u_unlit;
out vec4 frag_color;
void main() {
  if (u_unlit == 1) { frag_color = vec4(v_color, 1.0); return; }
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  frag_color = vec4(phong(v_color, n, view_dir(v_world)), 1.0);
}
)";

// The quad lies in the plane through the centre facing the eye. Under perspective the tangent
// cone from the eye cuts that plane in a circle of radius r d / sqrt(d^2 - r^2), wider than r.
const char* const kSphereVertex = R"(#version 330 core
layout(location = 0) in vec4 a_sphere;
layout(location = 1) in vec4 a_color;
uniform mat4 u_view_projection;
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform vec3 u_up;
uniform int u_ortho;
out vec3 v_point;
flat out vec4 v_sphere;
flat out vec4 v_color;
void main() {
  vec3 c = a_sphere.xyz;
  float r = a_sphere.w;
  vec3 w = u_ortho == 1 ? -u_forward : normalize(u_eye - c);
  vec3 right = normalize(cross(u_up, w));
  vec3 up = cross(w, right);
  float d2 = dot(u_eye - c, u_eye - c);
  float half_size = u_ortho == 1 ? r : r * sqrt(d2 / max(d2 - r * r, 1e-6 * d2));
  vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1)) * 2.0 - 1.0;
  v_point = c + 1.01 * half_size * (corner.x * right + corner.y * up);
  v_sphere = a_sphere;
  v_color = a_color;
  gl_Position = u_view_projection * vec4(v_point, 1.0);
}
)";

// The view ray through this pixel, from the quad's point (close to the sphere, so the quadratic
// keeps its precision in single floats), meets the sphere at its nearer root.
const char* const kSphereFragment = R"(
in vec3 v_point;
flat in vec4 v_sphere;
flat in vec4 v_color;
uniform mat4 u_view_projection;
out vec4 frag_color;
void main() {
  vec3 dir = view_dir(v_point);
  vec3 oc = v_point - v_sphere.xyz;
  float b = dot(oc, dir);
  float h = b * b - (dot(oc, oc) - v_sphere.w * v_sphere.w);
  if (h < 0.0) discard;
  vec3 p = v_point + (-b - sqrt(h)) * dir;
  vec3 n = (p - v_sphere.xyz) / v_sphere.w;
  frag_color = vec4(phong(v_color.rgb, n, dir), v_color.a);
  vec4 clip = u_view_projection * vec4(p, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
}
)";

// One triangle covering the viewport; each output pixel averages its 2x2 source block, taking
// the rows bottom-up so that glReadPixels returns the picture top-down.
const char* const kDownsampleVertex = R"(#version 330 core
void main() {
  gl_Position = vec4(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID & 2) * 2 - 1), 0.0, 1.0);
}
)";

const char* const kDownsampleFragment = R"(#version 330 core
uniform sampler2D u_source;
uniform int u_height;
out vec4 frag_color;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  ivec2 s = ivec2(2 * p.x, 2 * (u_height - 1 - p.y));
  frag_color = 0.25 * (texelFetch(u_source, s, 0) + texelFetch(u_source, s + ivec2(1, 0), 0) +
                       texelFetch(u_source, s + ivec2(0, 1), 0) + texelFetch(u_source, s + ivec2(1, 1), 0));
}
)";

unsigned int compile(GLenum type, const std::string& source) {
  const GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("GLSL compile error: ") + log);
  }
  return shader;
}

unsigned int link(const std::string& vertex_source, const std::string& fragment_source) {
  const GLuint program = glCreateProgram();
  const GLuint vertex = compile(GL_VERTEX_SHADER, vertex_source);
  const GLuint fragment = compile(GL_FRAGMENT_SHADER, fragment_source);
  glAttachShader(program, vertex);
  glAttachShader(program, fragment);
  glLinkProgram(program);
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("GLSL link error: ") + log);
  }
  return program;
}

// Text and its boxes in output pixels from the top-left; `u_top_first`: the framebuffer's row 0
// is the image's top row (after the box filter's flip). Glyphs are coverage in the atlas's red
// channel; boxes sample its solid corner.
const char* const kTextVertex = R"(#version 330 core
layout(location = 0) in vec2 a_pixel;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;
uniform vec2 u_size;
uniform int u_top_first;
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_uv = a_uv;
  v_color = a_color;
  float y = a_pixel.y / u_size.y * 2.0 - 1.0;
  gl_Position = vec4(a_pixel.x / u_size.x * 2.0 - 1.0, u_top_first == 1 ? y : -y, 0.0, 1.0);
}
)";

const char* const kTextFragment = R"(#version 330 core
in vec2 v_uv;
in vec4 v_color;
uniform sampler2D u_atlas;
out vec4 frag_color;
void main() { frag_color = vec4(v_color.rgb, v_color.a * texture(u_atlas, v_uv).r); }
)";

}  // namespace

unsigned int build_text_program() {
  return link(kTextVertex, kTextFragment);
}

unsigned int build_phong_program() {
  return link(kMeshVertex, std::string("#version 330 core\n") + kLighting + kMeshFragment);
}

unsigned int build_sphere_program() {
  return link(kSphereVertex, std::string("#version 330 core\n") + kLighting + kSphereFragment);
}

unsigned int build_downsample_program() {
  return link(kDownsampleVertex, kDownsampleFragment);
}

}  // namespace quadplan::render
