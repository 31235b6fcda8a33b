// Internal to the host's glTF loader: a primitive's material (factors, textures, texture
// coordinates, tangents) into its MeshData.
#pragma once

#include <string>

#include "scripts/host/gltf_read.h"
#include "scripts/host/gltf_scene.h"

namespace glcave::host::gltf {

// Reads the primitive's material into *mesh (its positions and normals already there);
// throws Bad naming the material, its texture property and `where` ("mesh M primitive P").
void readMaterial(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                  const std::string& where, MeshData* mesh);

}  // namespace glcave::host::gltf
