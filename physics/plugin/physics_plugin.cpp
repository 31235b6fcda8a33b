// libglcave_physics.so: rigid bodies (physics/rigid_world.h, Bullet) as a glcave-host plugin
// (ABI v1, scripts/host/plugin_abi.h), LoadPlugin("physics"). Bodies are numbered handles:
//   var ph = LoadPlugin("physics");
//   ph.box(hx, hy, hz, mass, x, y, z[, qx, qy, qz, qw[, friction, restitution]]) -> id (mass 0:
//   static)
//   ph.setVelocity(id, vx, vy, vz[, wx, wy, wz]);  ph.step(dt);
//   ph.pose(id) -> "x y z qx qy qz qw" (world, metres; the rotation a unit quaternion)
//   ph.count() -> bodies
// Every bad call raises one line naming the function and the argument.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "physics/rigid_world.h"
#include "scripts/host/plugin_abi.h"

namespace {

using glcave::physics::BoxDesc;
using glcave::physics::RigidWorld;

const glcave_host_services* host = nullptr;
RigidWorld* world = nullptr;  // made on load, deleted by shutdown

bool numbers(glcave_js_call* call, const char* fn, int first, int count, double* out) {
  for (int i = 0; i < count; ++i) {
    out[i] = host->arg_number(call, first + i);
    if (!std::isfinite(out[i])) {
      host->raise_error(call, (std::string("physics.") + fn + ": argument " +
                               std::to_string(first + i + 1) + " must be a finite number")
                                  .c_str());
      return false;
    }
  }
  return true;
}

int bodyArg(glcave_js_call* call, const char* fn) {
  double id;
  if (!numbers(call, fn, 0, 1, &id)) return -1;
  if (id < 0 || id >= world->bodyCount() || id != std::floor(id)) {
    host->raise_error(
        call, (std::string("physics.") + fn + ": no body " + std::to_string(static_cast<long>(id)))
                  .c_str());
    return -1;
  }
  return int(id);
}

void jsBox(glcave_js_call* call, void*) {
  const int n = host->arg_count(call);
  if (n != 7 && n != 11 && n != 13)
    return host->raise_error(call,
                             "physics.box(hx, hy, hz, mass, x, y, z[, qx, qy, qz, qw[, friction, "
                             "restitution]])");
  double v[13] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0.6, 0.1};
  if (!numbers(call, "box", 0, n, v)) return;
  BoxDesc d;
  d.halfExtents = {v[0], v[1], v[2]};
  d.mass = float(v[3]);
  d.position = {v[4], v[5], v[6]};
  d.rotation = glm::quat(float(v[10]), float(v[7]), float(v[8]), float(v[9]));
  d.friction = float(v[11]);
  d.restitution = float(v[12]);
  std::string error;
  const int id = world->addBox(d, &error);
  if (id < 0) return host->raise_error(call, ("physics.box: " + error.substr(9)).c_str());
  host->return_number(call, id);
}

void jsSetVelocity(glcave_js_call* call, void*) {
  const int id = bodyArg(call, "setVelocity");
  if (id < 0) return;
  const int n = host->arg_count(call);
  if (n != 4 && n != 7)
    return host->raise_error(call, "physics.setVelocity(id, vx, vy, vz[, wx, wy, wz])");
  double v[6] = {0, 0, 0, 0, 0, 0};
  if (!numbers(call, "setVelocity", 1, n - 1, v)) return;
  world->setVelocity(id, {v[0], v[1], v[2]}, {v[3], v[4], v[5]});
}

void jsStep(glcave_js_call* call, void*) {
  double dt;
  if (!numbers(call, "step", 0, 1, &dt)) return;
  if (dt < 0 || dt > 1) return host->raise_error(call, "physics.step: dt must be 0..1 seconds");
  world->step(dt);
}

void jsPose(glcave_js_call* call, void*) {
  const int id = bodyArg(call, "pose");
  if (id < 0) return;
  const glm::vec3 p = world->position(id);
  const glm::quat q = world->rotation(id);
  char buf[200];
  std::snprintf(buf, sizeof buf, "%.7g %.7g %.7g %.7g %.7g %.7g %.7g", p.x, p.y, p.z, q.x, q.y, q.z,
                q.w);
  host->return_string(call, buf);
}

void jsCount(glcave_js_call* call, void*) {
  host->return_number(call, world->bodyCount());
}

const glcave_plugin_function functions[] = {{"box", jsBox},     {"setVelocity", jsSetVelocity},
                                            {"step", jsStep},   {"pose", jsPose},
                                            {"count", jsCount}, {nullptr, nullptr}};

void shutdown(void*) {
  delete world;
  world = nullptr;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int glcave_plugin_entry(
    const glcave_host_services* services, glcave_plugin_info* info, char* error, int error_size) {
  if (services->abi_version != GLCAVE_PLUGIN_ABI_VERSION) {
    std::snprintf(error, static_cast<size_t>(error_size), "host ABI %d, plugin ABI %d",
                  services->abi_version, GLCAVE_PLUGIN_ABI_VERSION);
    return 1;
  }
  host = services;
  if (!world) world = new RigidWorld();
  info->abi_version = GLCAVE_PLUGIN_ABI_VERSION;
  info->name = "physics";
  info->version = "1.0";
  info->functions = functions;
  info->state = nullptr;
  info->shutdown = shutdown;
  return 0;
}
