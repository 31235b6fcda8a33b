#include "scripts/host/scene_graph.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>

namespace glcave::host {

SceneGraph::SceneGraph() {
  create("root");
}

int SceneGraph::create(const std::string& name) {
  nodes_.emplace_back();
  nodes_.back().name = name;
  return static_cast<int>(nodes_.size()) - 1;
}

bool SceneGraph::setParent(int node, int parent, std::string* error) {
  if (!valid(node) || (parent != -1 && !valid(parent))) {
    if (error) *error = "no such node";
    return false;
  }
  if (node == kRoot) {
    if (error) *error = "the scene root has no parent";
    return false;
  }
  for (int p = parent; p != -1; p = nodes_[static_cast<size_t>(p)].parent)
    if (p == node) {
      if (error)
        *error = "'" + nodes_[static_cast<size_t>(parent)].name + "' is '" + name(node) +
                 "' or below it (a cycle)";
      return false;
    }
  Node& n = at(node);
  if (n.parent != -1) {
    auto& sib = at(n.parent).children;
    sib.erase(std::find(sib.begin(), sib.end(), node));
  }
  n.parent = parent;
  if (parent != -1) at(parent).children.push_back(node);
  return true;
}

void SceneGraph::setRotation(int node, glm::vec4 q) {
  float len = glm::length(q);
  at(node).r = len > 0 ? q / len : glm::vec4(0, 0, 0, 1);
}

glm::mat4 SceneGraph::local(int node) const {
  const Node& n = nodes_[static_cast<size_t>(node)];
  glm::mat4 m = glm::mat4_cast(glm::quat(n.r.w, n.r.x, n.r.y, n.r.z));
  // translate * rotate * scale, without building three matrices
  for (int c = 0; c < 3; ++c) m[c] *= n.s[c];
  m[3] = glm::vec4(n.t, 1);
  return m;
}

glm::mat4 SceneGraph::world(int node) const {
  glm::mat4 m = local(node);
  for (int p = parent(node); p != -1; p = parent(p)) m = local(p) * m;
  return m;
}

int SceneGraph::find(int node, const std::string& want) const {
  if (name(node) == want) return node;
  for (int c : children(node))
    if (int f = find(c, want); f != -1) return f;
  return -1;
}

void SceneGraph::collect(std::vector<Draw>* draws, std::vector<Lit>* lights) const {
  struct Item {
    int node;
    glm::mat4 parent;
  };
  std::vector<Item> stack{{kRoot, glm::mat4(1)}};
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    const Node& n = nodes_[static_cast<size_t>(it.node)];
    if (!n.visible) continue;
    glm::mat4 w = it.parent * local(it.node);
    for (int m : n.meshes) draws->push_back({m, w});
    if (n.light) lights->push_back({*n.light, glm::vec3(w[3]), glm::normalize(-glm::vec3(w[2]))});
    for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.push_back({*c, w});
  }
}

}  // namespace glcave::host
