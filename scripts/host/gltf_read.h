// Internal to the host's glTF loader (gltf_scene.cpp, gltf_material.cpp): the error every
// check throws and a checked, typed read of an accessor.
#pragma once

#include <tiny_gltf.h>

#include <cstring>
#include <string>
#include <vector>

namespace glcave::host::gltf {

// What is wrong with the file, without the file's name (loadGltf adds it).
struct Bad {
  std::string what;
};

// The accessor's elements as `components` values of T each, with every byte range checked.
template <class T>
std::vector<T> readAccessor(const tinygltf::Model& m, int index, int components, int type_code,
                            const char* what) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size()))
    throw Bad{std::string(what) + ": accessor " + std::to_string(index) + " does not exist"};
  const auto& a = m.accessors[static_cast<size_t>(index)];
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size()))
    throw Bad{std::string(what) + ": accessor " + std::to_string(index) + " has no buffer view"};
  const auto& v = m.bufferViews[static_cast<size_t>(a.bufferView)];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size()))
    throw Bad{std::string(what) + ": buffer view " + std::to_string(a.bufferView) +
              " has no buffer"};
  const auto& b = m.buffers[static_cast<size_t>(v.buffer)];
  int comp_bytes = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  int ncomp = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  if (a.componentType != type_code || ncomp != components)
    throw Bad{std::string(what) + ": accessor " + std::to_string(index) +
              " has an unsupported type"};
  size_t elem = static_cast<size_t>(comp_bytes) * static_cast<size_t>(ncomp);
  size_t stride = v.byteStride ? v.byteStride : elem;
  size_t start = v.byteOffset + a.byteOffset;
  size_t end = a.count ? start + stride * (a.count - 1) + elem : start;
  if (end > v.byteOffset + v.byteLength || v.byteOffset + v.byteLength > b.data.size())
    throw Bad{std::string(what) + ": accessor " + std::to_string(index) +
              " reaches past its buffer (" + std::to_string(end) + " > " +
              std::to_string(b.data.size()) + " bytes)"};
  std::vector<T> out(a.count * static_cast<size_t>(components));
  for (size_t i = 0; i < a.count; ++i)
    std::memcpy(&out[i * static_cast<size_t>(components)], b.data.data() + start + i * stride,
                elem);
  return out;
}

}  // namespace glcave::host::gltf
