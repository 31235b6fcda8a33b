/* The avatar plugin's skinned mesh for other plugins (C, version 1; docs/avatar.md "The skinned
 * mesh for other plugins"). libglcave_avatar.so exports glcave_avatar_skinned_mesh; another
 * plugin in the same glcave-host process finds it with
 *   void* h = dlopen("libglcave_avatar.so", RTLD_NOW | RTLD_NOLOAD);   (the loaded plugin, by
 *   its soname; NULL when the script has not loaded "avatar")
 *   glcave_avatar_skinned_mesh_fn f = dlsym(h, GLCAVE_AVATAR_SKINNED_MESH);
 * so the host's plugin ABI (scripts/host/plugin_abi.h) stays as it is. The VLF plugin uses it to
 * draw a character as a dynamic object (vlf.dynamicAvatar). */
#ifndef GLCAVE_AVATAR_MESH_EXPORT_H
#define GLCAVE_AVATAR_MESH_EXPORT_H

#ifdef __cplusplus
extern "C" {
#endif

#define GLCAVE_AVATAR_MESH_VERSION 1

typedef struct glcave_avatar_mesh {
  int version; /* GLCAVE_AVATAR_MESH_VERSION, set by the caller */
  /* Filled by the call; the arrays belong to the plugin and stay valid until the next call for
   * the same character, its unload, or the plugin's shutdown. */
  int vertex_count;
  const float* positions; /* 3 floats per vertex, world space (setBody's placement applied) */
  const float* normals;   /* 3 floats per vertex, world space, unit length */
  int index_count;        /* 3 per triangle, every part of the mesh */
  const unsigned* indices;
  float diffuse[4]; /* the first part's diffuse colour (linear RGBA) */
} glcave_avatar_mesh;

/* Skins character `id` on the CPU (the pose of its last update, the same palette and method,
 * LBS or DQS, the GPU skinner draws with; skinOnCpu in avatar/skin_mesh.h) into *out. Returns
 * 0, or non-zero with a one-line reason in error[0..error_size-1] (no such character, version
 * mismatch). */
typedef int (*glcave_avatar_skinned_mesh_fn)(int id, glcave_avatar_mesh* out, char* error,
                                             int error_size);
#define GLCAVE_AVATAR_SKINNED_MESH "glcave_avatar_skinned_mesh"

#ifdef __cplusplus
}
#endif

#endif
