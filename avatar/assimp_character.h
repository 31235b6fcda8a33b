// Skinned meshes from the formats libassimp reads (DirectX .x, FBX, COLLADA, ...; Debian's
// libassimp-dev), turned into a Cal3D core model in memory: the nodes that are bones, and
// their ancestors, become CalCoreBones (rest pose from the node transforms, bone space from
// the meshes' offset matrices), each mesh a CalCoreMesh with at most four influences per
// vertex (the strongest, renormalised: what the GPU skinner takes), each node animation a
// CalCoreAnimation. From there on it is a Cal3dCharacter like any other: CalMixer, IK, the
// GPU skinner. docs/avatar.md ("Other formats through assimp").
#pragma once

#include <memory>
#include <string>

#include "avatar/cal3d_character.h"

namespace glcave::avatar {

struct AssimpOptions {
  // The file's up axis: "y" (as assimp gives it: right-handed, y up; a DirectX .x file's
  // left-handed coordinates are already converted by assimp) or "z" (turned -90 degrees about
  // x, so that +z becomes +y and +y becomes -z).
  std::string up = "y";
  float scale = 1;      // model units to the scene's (metres); applied after everything else
  bool ground = false;  // move the rest pose's lowest vertex to y = 0 (feet on the floor)
};

// "up=z,scale=0.01,ground" (any order, comma separated; "ground" alone means ground=1).
// False with *error naming the bad item.
bool parseAssimpOptions(const std::string& text, AssimpOptions* out, std::string* error);

// Whether the plugin hands `path` to assimp: the extensions of formats that carry skins
// (.x .fbx .dae .smd .md5mesh .ms3d .b3d .iqm .blend), case-insensitive.
bool isAssimpSkinFormat(const std::string& path);
// The list above, for error messages.
const char* assimpSkinFormats();

// The assimp post-processing flags the loader reads with (triangulate, identical vertices
// joined (a .x file repeats them per face corner), normals where missing,
// validation), so tests can import the same file the same way.
unsigned assimpImportFlags();

// nullptr with one line in *error, "PATH: what" (not found, assimp's own reason for not
// reading it, no mesh with bones, a bone naming no node, a bone or offset matrix that scales,
// too many vertices for Cal3D's indices). What loads but not as the file has it (vertices
// with more than four influences, weights that do not sum to 1, unweighted vertices, meshes
// without bones left out, channels on nodes outside the skeleton, scaling keys) is in the
// character's warnings(), one line each.
std::unique_ptr<Cal3dCharacter> loadAssimp(const std::string& path, const AssimpOptions& options,
                                           std::string* error);

}  // namespace glcave::avatar
