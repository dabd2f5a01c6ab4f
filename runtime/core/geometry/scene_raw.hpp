// A loaded scene as one raw file (`relief scene S.gltf --write-raw F.rscene`): how a scene travels to the GPU machine,
// whose binaries carry neither tinygltf nor an image library (relief-gpu-bench --scene). It holds what the renderer
// and the scene's pixels use: the meshes as loaded (tangents included), the draws and the cameras.
//
// Format: the text line "RELIEFSCENE 1\n", then little-endian binary: u32 mesh count; per mesh a string (u32 length,
// bytes), u32 vertex count, u32 index count, the vertices (12 floats each: position, normal, uv, tangent) and the
// indices (u32); u32 draw count; per draw i32 mesh, a string (its node) and 16 floats (the model matrix, column-major);
// u32 camera count; per camera a string, 16 floats (camera to world), f32 yfov, u8 + f32 aspect (present, value),
// f32 znear, u8 + f32 zfar.
#pragma once
#include <filesystem>
#include <string>

#include "core/geometry/scene.hpp"

namespace relief {
bool save_raw_scene(const std::filesystem::path& path, const Scene& scene, std::string* error);
// Refuses a file that is not one, or that ends early or claims more than it holds, naming the file.
bool load_raw_scene(const std::filesystem::path& path, Scene* out, std::string* error);
}  // namespace relief
