// Unit meshes, built on the CPU and placed by a model matrix when drawn.
#pragma once

#include <cstdint>
#include <vector>

namespace quadplan::render {

struct Mesh {
  std::vector<float> vertices;         // x y z nx ny nz, interleaved
  std::vector<std::uint32_t> indices;  // triangles
};

// Unit sphere at the origin; `stacks` x `slices` quads (32 x 24 gives ~1.5 k triangles).
Mesh unit_sphere(int slices, int stacks);
// Capped cylinder of radius 1 from z = 0 to z = 1.
Mesh unit_cylinder(int slices);

}  // namespace quadplan::render
