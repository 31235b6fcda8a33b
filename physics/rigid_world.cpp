#include "physics/rigid_world.h"

#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <vector>

namespace glcave::physics {

struct RigidWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btBoxShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motions;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
};

RigidWorld::RigidWorld(glm::vec3 gravity) : impl_(std::make_unique<Impl>()) {
  impl_->world.setGravity(btVector3(gravity.x, gravity.y, gravity.z));
}

RigidWorld::~RigidWorld() {
  for (auto& b : impl_->bodies) impl_->world.removeRigidBody(b.get());
}

int RigidWorld::addBox(const BoxDesc& d, std::string* error) {
  const glm::vec3 h = d.halfExtents;
  if (!(std::isfinite(h.x) && std::isfinite(h.y) && std::isfinite(h.z) && h.x > 0 && h.y > 0 &&
        h.z > 0)) {
    *error = "physics: a box's half extents must be finite and > 0";
    return -1;
  }
  if (!(std::isfinite(d.mass) && d.mass >= 0)) {
    *error = "physics: a box's mass must be finite and >= 0 (0: static)";
    return -1;
  }
  const float qn = glm::length(glm::vec4(d.rotation.x, d.rotation.y, d.rotation.z, d.rotation.w));
  if (!(qn > 1e-6f) || !std::isfinite(qn) || !std::isfinite(d.position.x) ||
      !std::isfinite(d.position.y) || !std::isfinite(d.position.z)) {
    *error = "physics: a box's position must be finite and its rotation a non-zero quaternion";
    return -1;
  }
  const glm::quat q = d.rotation / qn;
  auto shape = std::make_unique<btBoxShape>(btVector3(h.x, h.y, h.z));
  btVector3 inertia(0, 0, 0);
  if (d.mass > 0) shape->calculateLocalInertia(d.mass, inertia);
  auto motion = std::make_unique<btDefaultMotionState>(btTransform(
      btQuaternion(q.x, q.y, q.z, q.w), btVector3(d.position.x, d.position.y, d.position.z)));
  btRigidBody::btRigidBodyConstructionInfo info(d.mass, motion.get(), shape.get(), inertia);
  info.m_friction = d.friction;
  info.m_restitution = d.restitution;
  auto body = std::make_unique<btRigidBody>(info);
  impl_->world.addRigidBody(body.get());
  impl_->shapes.push_back(std::move(shape));
  impl_->motions.push_back(std::move(motion));
  impl_->bodies.push_back(std::move(body));
  return int(impl_->bodies.size()) - 1;
}

void RigidWorld::setVelocity(int id, glm::vec3 v, glm::vec3 w) {
  btRigidBody& b = *impl_->bodies[size_t(id)];
  b.setLinearVelocity(btVector3(v.x, v.y, v.z));
  b.setAngularVelocity(btVector3(w.x, w.y, w.z));
  b.activate(true);
}

void RigidWorld::step(double dt, double fixedStep) {
  if (!(dt > 0) || !(fixedStep > 0)) return;
  dt = std::min(dt, 1.0);
  const int maxSub = std::min(64, int(std::ceil(dt / fixedStep)) + 1);
  impl_->world.stepSimulation(btScalar(dt), maxSub, btScalar(fixedStep));
}

glm::vec3 RigidWorld::position(int id) const {
  btTransform t;
  impl_->bodies[size_t(id)]->getMotionState()->getWorldTransform(t);
  const btVector3& o = t.getOrigin();
  return {o.x(), o.y(), o.z()};
}

glm::quat RigidWorld::rotation(int id) const {
  btTransform t;
  impl_->bodies[size_t(id)]->getMotionState()->getWorldTransform(t);
  const btQuaternion r = t.getRotation();
  return glm::quat(float(r.w()), float(r.x()), float(r.y()), float(r.z()));
}

glm::vec3 RigidWorld::linearVelocity(int id) const {
  const btVector3& v = impl_->bodies[size_t(id)]->getLinearVelocity();
  return {v.x(), v.y(), v.z()};
}

bool RigidWorld::sleeping(int id) const {
  return impl_->bodies[size_t(id)]->getActivationState() == ISLAND_SLEEPING;
}

int RigidWorld::bodyCount() const {
  return int(impl_->bodies.size());
}

}  // namespace glcave::physics
