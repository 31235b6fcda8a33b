// The script's scene graph: nodes with a parent, a local translate/rotate/scale transform,
// meshes (the renderer's mesh ids) and an optional punctual light. Node 0 is the root; what is
// not reachable from it is not drawn. Node ids are never reused.
#pragma once

#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <vector>

#include "scripts/host/gltf_scene.h"

namespace glcave::host {

class SceneGraph {
 public:
  SceneGraph();
  static constexpr int kRoot = 0;

  int create(const std::string& name);  // a node without a parent
  bool valid(int id) const { return id >= 0 && id < static_cast<int>(nodes_.size()); }
  size_t size() const { return nodes_.size(); }

  // Makes `node` a child of `parent` (-1: detached), keeping its local transform. False with
  // *error when that would make a cycle or a node is unknown; the root cannot be reparented.
  bool setParent(int node, int parent, std::string* error);
  int parent(int node) const { return nodes_[static_cast<size_t>(node)].parent; }
  const std::vector<int>& children(int node) const {
    return nodes_[static_cast<size_t>(node)].children;
  }
  const std::string& name(int node) const { return nodes_[static_cast<size_t>(node)].name; }

  void setTranslation(int node, glm::vec3 t) { at(node).t = t; }
  void setRotation(int node, glm::vec4 xyzw);  // normalised
  void setScale(int node, glm::vec3 s) { at(node).s = s; }
  glm::vec3 translation(int node) const { return nodes_[static_cast<size_t>(node)].t; }
  glm::vec4 rotation(int node) const { return nodes_[static_cast<size_t>(node)].r; }
  glm::vec3 scale(int node) const { return nodes_[static_cast<size_t>(node)].s; }
  void setVisible(int node, bool v) { at(node).visible = v; }
  bool visible(int node) const { return nodes_[static_cast<size_t>(node)].visible; }

  void addMesh(int node, int mesh) { at(node).meshes.push_back(mesh); }
  const std::vector<int>& meshes(int node) const {
    return nodes_[static_cast<size_t>(node)].meshes;
  }
  void setLight(int node, std::optional<LightData> l) { at(node).light = l; }
  const std::optional<LightData>& light(int node) const {
    return nodes_[static_cast<size_t>(node)].light;
  }

  glm::mat4 local(int node) const;
  // Computed from the parents now (valid at any time, not only after update()).
  glm::mat4 world(int node) const;
  // A descendant (or the node itself) called `name`, depth first; -1 when none.
  int find(int node, const std::string& name) const;

  // What a frame draws: every visible node reachable from the root, world matrices computed
  // once top-down.
  struct Draw {
    int mesh;
    glm::mat4 world;
  };
  struct Lit {
    LightData light;
    glm::vec3 position, direction;  // world; direction = the node's -z
  };
  void collect(std::vector<Draw>* draws, std::vector<Lit>* lights) const;

 private:
  struct Node {
    std::string name;
    int parent = -1;
    std::vector<int> children;
    glm::vec3 t{0}, s{1};
    glm::vec4 r{0, 0, 0, 1};
    bool visible = true;
    std::vector<int> meshes;
    std::optional<LightData> light;
  };
  Node& at(int id) { return nodes_[static_cast<size_t>(id)]; }
  std::vector<Node> nodes_;
};

}  // namespace glcave::host
